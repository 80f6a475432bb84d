#pragma once
// The build's identity, for manifests and --version: generated at build time (cmake/version.cmake).

namespace dronegame {

/// The git commit the binary was built from (12 hex digits, "-dirty" with uncommitted changes to
/// tracked files), or "unknown" outside a git checkout.
const char* GitCommit();
/// The project version (CMakeLists.txt).
const char* Version();

}  // namespace dronegame
