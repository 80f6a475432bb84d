# libFuzzer targets (clang only; bench/fuzz.sh configures a build of their own with
# -DDRONEGAME_FUZZ=ON and runs each for a bounded time).
foreach(target config_fuzzer messages_fuzzer)
  add_executable(${target} ${target}.cc)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE dronegame_warnings)
endforeach()
target_link_libraries(config_fuzzer PRIVATE dronegame::io dronegame::core)
target_link_libraries(messages_fuzzer PRIVATE dronegame::dds)
