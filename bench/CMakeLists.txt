find_package(benchmark REQUIRED)
add_executable(best_response_bench best_response_bench.cc)
target_link_libraries(best_response_bench PRIVATE dronegame::core benchmark::benchmark dronegame_warnings)
# Fast DDS's round trips alone, without the protocol or the solver (bench/dds_roundtrip.sh).
add_executable(dds_roundtrip dds_roundtrip.cc)
target_link_libraries(dds_roundtrip PRIVATE dronegame::dds dronegame_warnings)
