#pragma once
// The error policy (README.md, section Layout):
//  - bad user input (configs, scenario parameters, files): throw InputError with a precise message;
//    main() turns it into exit code 2;
//  - an output that cannot be written while a run goes on (a full disk, an I/O error): throw
//    OutputError naming the file and the reason; exit code 5, the run marked incomplete;
//  - expected runtime outcomes (no convergence, divergence, a lost peer): values in summaries;
//  - broken internal invariants: DG_CHECK aborts loudly with the failed condition.

#include <stdexcept>
#include <string>

namespace dronegame {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/// A file of a run could not be written (exit code 5; not the user's input).
class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& what) : std::runtime_error(what) {}
};

[[noreturn]] void CheckFailed(const char* condition, const char* file, int line, const char* msg);

}  // namespace dronegame

#define DG_CHECK(cond, msg)                                           \
  do {                                                                \
    if (!(cond)) ::dronegame::CheckFailed(#cond, __FILE__, __LINE__, msg); \
  } while (false)
