#include "dronegame/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace dronegame {

void CheckFailed(const char* condition, const char* file, int line, const char* msg) {
  std::fprintf(stderr, "dronegame: internal error: %s (%s) at %s:%d\n", msg, condition, file, line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace dronegame
