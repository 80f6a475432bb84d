// libFuzzer target: the strict config loader (io/config.h ParseConfig) and the scenario generator
// on arbitrary bytes. Anything but a Config or an InputError is a bug (a crash, a hang, another
// exception). Built and run by bench/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).
#include <cstddef>
#include <cstdint>
#include <string>

#include "dronegame/core/error.h"
#include "dronegame/core/scenario.h"
#include "dronegame/io/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dronegame::Config c = dronegame::ParseConfig(text, "fuzz.yaml", {});
    (void)dronegame::MakeScenario(c.scenario, c.game);
  } catch (const dronegame::InputError&) {
    // refused, as it should be
  }
  return 0;
}
