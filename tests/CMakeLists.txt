find_package(GTest REQUIRED)

# Unit tests of the numeric core and the file adapters: no DDS.
foreach(name dynamics_test cost_test solver_test scenario_test metrics_test simulation_test config_test)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE dronegame::core dronegame::io GTest::gtest_main dronegame_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endforeach()

# The executable itself: bad input, determinism, divergence, sweeps, shipped configs, SIGINT.
foreach(name bad_config determinism divergence sweep configs_run interrupt)
  add_test(NAME cli_${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_${name}_test.sh
    $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
endforeach()

# Generated DDS type support (serialisation only, no participant).
add_executable(msgs_test msgs_test.cc)
target_link_libraries(msgs_test PRIVATE dronegame::msgs GTest::gtest_main)
gtest_discover_tests(msgs_test DISCOVERY_TIMEOUT 30)
