find_package(GTest REQUIRED)

# Unit tests of the numeric core and the file adapters: no DDS.
foreach(name dynamics_test cost_test solver_test scenario_test metrics_test simulation_test config_test)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE dronegame::core dronegame::io GTest::gtest_main dronegame_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endforeach()

# The executable itself: bad input, determinism, divergence, sweeps.
add_test(NAME cli_bad_config COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_config_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_determinism COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_determinism_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_divergence COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_divergence_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_configs_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_configs_run_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_interrupt COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_interrupt_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
