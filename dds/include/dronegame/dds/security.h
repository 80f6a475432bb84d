#pragma once
// DDS Security for a run (`swarm.security: on`, docs/distributed.md): the material's layout
// (dds/security/make-run-keys.sh makes it: a run-local CA, one identity and one signed
// permissions file per participant, a signed governance), the Fast DDS properties that switch
// the built-in plugins on, and the checks the launcher makes before any process uses it
// (Fast DDS itself says only "Cannot create participant" for a bad signature).

#include <string>
#include <utility>
#include <vector>

namespace dronegame::dds {

/// The files of participant `name` in material directory `dir`.
struct SecurityFiles {
  std::string ca, governance, certificate, private_key, permissions;
};
SecurityFiles SecurityFilesOf(const std::string& dir, const std::string& name);

/// The participant properties (name, value) of Fast DDS's built-in plugins: PKI-DH
/// authentication, Access-Permissions, AES-GCM-GMAC encryption.
std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& f);

/// The material script next to the binaries (share/dronegame/security/make-run-keys.sh).
std::string SecurityScript();

/// The domain id a governance document (its XML, e.g. the verified text of governance.p7s)
/// grants ("" if it names none).
std::string GovernanceDomainOf(const std::string& file);

/// Whether a governance document (its XML) controls joining (enable_join_access_control; true
/// when it does not say): only then does a remote participant's grant have to name the domain.
bool GovernanceControlsJoin(const std::string& file);

/// The grants of a permissions document (its XML, e.g. the verified text of permissions.p7s),
/// in order: each one's subject name and validity as written ("" for what it lacks), and the
/// DDS domains its allow rules name, as Fast DDS 2.9 keeps them: an id N as (N, 0), an id range
/// as (min, max), a bound left out as 0.
struct PermissionsGrant {
  std::string subject, not_before, not_after;
  std::vector<std::pair<long long, long long>> allowed_domains;
  /// Whether an allow rule names `domain`, read as Fast DDS 2.9 reads the pairs ((first, 0):
  /// first alone; else first to second). Where the governance controls joining, Fast DDS
  /// refuses a remote participant whose grant has none (check_remote_participant: "Not found a
  /// rule allowing to use the domain_id"), while its own participant is created: it would
  /// never be matched.
  bool Allows(long long domain) const;
};
std::vector<PermissionsGrant> GrantsOf(const std::string& file);

/// A grant's time (%Y-%m-%dT%H:%M:%S) as Fast DDS 2.9 reads it, in local time (std::mktime);
/// -1 if it is not one.
long long GrantTime(const std::string& text);

}  // namespace dronegame::dds
