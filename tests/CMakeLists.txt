find_package(GTest REQUIRED)

# Unit tests of the numeric core and the file adapters: no DDS.
foreach(name dynamics_test cost_test comm_test solver_test best_response_test scenario_test metrics_test simulation_test control_loop_test config_test orca_test parallel_test csv_test step_pipeline_test)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE dronegame::core dronegame::io GTest::gtest_main dronegame_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
endforeach()

# The executable itself: bad input, determinism, divergence, sweeps, shipped configs, SIGINT.
foreach(name bad_config determinism divergence sweep configs_run interrupt outdir full_disk shard sweep_resume)
  add_test(NAME cli_${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_${name}_test.sh
    $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
endforeach()
set_tests_properties(cli_full_disk PROPERTIES SKIP_RETURN_CODE 77)

# Generated DDS type support (serialisation only, no participant).
add_executable(msgs_test msgs_test.cc)
target_link_libraries(msgs_test PRIVATE dronegame::msgs GTest::gtest_main)
gtest_discover_tests(msgs_test DISCOVERY_TIMEOUT 30)
# The message conversions and their checks (dds/convert.h): CDR round trips, no participant.
add_executable(convert_test convert_test.cc)
target_link_libraries(convert_test PRIVATE dronegame::dds GTest::gtest_main dronegame_warnings)
gtest_discover_tests(convert_test DISCOVERY_TIMEOUT 30)
# Who holds a UDP port, and the participant ids the launcher takes (dds/ports.h): no participant.
add_executable(ports_test ports_test.cc)
target_link_libraries(ports_test PRIVATE dronegame::dds GTest::gtest_main dronegame_warnings)
gtest_discover_tests(ports_test DISCOVERY_TIMEOUT 30)
add_executable(security_test security_test.cc)
target_link_libraries(security_test PRIVATE dronegame::dds GTest::gtest_main dronegame_warnings)
gtest_discover_tests(security_test DISCOVERY_TIMEOUT 30)

# The distributed simulator: real processes over real Fast DDS (loopback), started by the
# launcher. Each test uses its own run directory and the launcher its own DDS domain.
foreach(name equivalence practical determinism lost_planner lost_monitor teardown end loopback bad_input comm orphan readiness config_mismatch frozen_hubs)
  add_test(NAME dist_${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dist_${name}_test.sh
    $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
  set_tests_properties(dist_${name} PROPERTIES TIMEOUT 300 LABELS distributed)
endforeach()
# dist_end's second run uses shared memory: its segments, while they exist, are new entries in
# /dev/shm for every other test that checks nothing of its own is left there (assert_clean).
# It runs alone (its two runs take about a second).
set_tests_properties(dist_end PROPERTIES RUN_SERIAL TRUE)

# What researchers read: `dronegame plot` (matplotlib PNGs) and `dronegame view` (the run browser,
# in headless Chromium without network; skipped where no network namespace can be made).
# Seeded mutations of the shipped configs and random --set values: exit 0 or 2, never worse.
add_test(NAME fuzz_config COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_config_test.py $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR} 400)
add_test(NAME baselines_report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/baselines_report_test.sh $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME docs_links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_links_test.py ${CMAKE_SOURCE_DIR})
# Every config key in the reference (docs/config.md, docs/comm.md), with the default the code has.
add_test(NAME docs_config COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_config_test.py $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME slurm_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME reports COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reports_test.sh $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME helpers_damaged COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/helpers_damaged_test.sh $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
add_test(NAME plot COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.sh $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
set_tests_properties(plot PROPERTIES TIMEOUT 300)
add_test(NAME viewer COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
set_tests_properties(viewer PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# A foreign participant publishing on the run's topics: its samples are dropped and counted.
add_executable(rogue_participant rogue_participant.cc)
target_link_libraries(rogue_participant PRIVATE dronegame::dds dronegame_warnings)
add_test(NAME dist_foreign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dist_foreign_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR} $<TARGET_FILE:rogue_participant>)
set_tests_properties(dist_foreign PROPERTIES TIMEOUT 300 LABELS distributed)

# cmake --install gives a relocatable prefix that runs from anywhere.
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install PROPERTIES LABELS distributed)

# docker/: the compose file and its profile, checked without a Docker engine.
add_test(NAME docker_compose COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docker_compose_test.py ${CMAKE_SOURCE_DIR})

# A real lossy network path between two network namespaces (needs root; skipped otherwise).
add_test(NAME netns_loss COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_loss_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
set_tests_properties(netns_loss PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS distributed)

# A foreign participant of another vendor (Cyclone DDS 0.10, C API) on a run's domain: `read`
# counts the samples of every topic it discovers, `write` publishes bogus samples on the run's
# topics (Debian: cyclonedds-dev, cyclonedds-tools; scripts/install-deps.sh installs them).
# idlc writes its C type support (dronegame.c, dronegame.h) into this directory of the build
# tree; only cyclone_peer sees that include directory (the Fast DDS dronegame.h of dronegame::msgs
# lives in build/idl/generated).
find_package(CycloneDDS REQUIRED)
enable_language(C)
# Final extensibility, stated: what Fast DDS 2.9 (plain CDR) uses, and idlc stays quiet.
idlc_generate(TARGET cyclone_msgs FILES ${CMAKE_SOURCE_DIR}/idl/dronegame.idl DEFAULT_EXTENSIBILITY final)
add_executable(cyclone_peer cyclone_peer.c)
set_target_properties(cyclone_peer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(cyclone_peer PRIVATE -Wall -Wextra)
target_link_libraries(cyclone_peer PRIVATE cyclone_msgs CycloneDDS::ddsc m)
# Cyclone DDS readers before and during a run, a Cyclone writer on our topics, and two runs
# started at once on swarm.domain auto.
add_test(NAME dist_shared_domain COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dist_shared_domain_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR} $<TARGET_FILE:cyclone_peer>)
set_tests_properties(dist_shared_domain PROPERTIES TIMEOUT 300 LABELS distributed)
# swarm.security: on, against intruders of both vendors, and tampered material.
add_test(NAME dist_security COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dist_security_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR} $<TARGET_FILE:cyclone_peer> $<TARGET_FILE:rogue_participant>)
set_tests_properties(dist_security PROPERTIES TIMEOUT 300 LABELS distributed)
# 60 secured planner processes start (in waves) and run.
add_test(NAME dist_security_scale COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dist_security_scale_test.sh
  $<TARGET_FILE:dronegame> ${CMAKE_SOURCE_DIR})
set_tests_properties(dist_security_scale PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS distributed)
