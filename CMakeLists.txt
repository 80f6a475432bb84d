cmake_minimum_required(VERSION 3.22)
project(dronegame VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(DRONEGAME_SANITIZE "" CACHE STRING "Sanitizers to build with: address, undefined, address,undefined or thread")
option(DRONEGAME_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(DRONEGAME_FUZZ "Build the libFuzzer targets under fuzz/ (clang; bench/fuzz.sh)" OFF)

add_library(dronegame_warnings INTERFACE)
target_compile_options(dronegame_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion
  # GCC 12 false positives inside libstdc++ and yaml-cpp headers (GCC bugs 105329, 106199).
  -Wno-restrict -Wno-dangling-pointer)
if(DRONEGAME_SANITIZE)
  target_compile_options(dronegame_warnings INTERFACE -fsanitize=${DRONEGAME_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(dronegame_warnings INTERFACE -fsanitize=${DRONEGAME_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

# The git commit for manifests and --version, regenerated at every build (cmake/version.cmake).
set(DRONEGAME_VERSION_CC ${CMAKE_BINARY_DIR}/generated/version.cc)
add_custom_target(dronegame_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${DRONEGAME_VERSION_CC}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${DRONEGAME_VERSION_CC}
  COMMENT "dronegame: git commit")
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${DRONEGAME_VERSION_CC}
  -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(idl)
add_subdirectory(dds)
add_subdirectory(world)
add_subdirectory(planner)
add_subdirectory(monitor)
add_subdirectory(app)

# `cmake --install build --prefix P`: a relocatable tree. The binaries find their data relative
# to their own directory (P/bin -> P/share/dronegame: DDS profiles, plot and view helpers, the
# viewer's assets), so P can be moved or copied anywhere; P/share/dronegame/configs holds the
# shipped scenarios and sweeps.
install(TARGETS dronegame dronegame-world dronegame-planner dronegame-monitor RUNTIME DESTINATION bin)
install(DIRECTORY ${CMAKE_BINARY_DIR}/share/dronegame DESTINATION share PATTERN __pycache__ EXCLUDE)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/configs/ DESTINATION share/dronegame/configs)
# The report helpers the sweep files name (scripts/*_report.py, with the run_files.py they import):
# P/share/dronegame/scripts/table1_report.py and so on.
file(GLOB DRONEGAME_REPORTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scripts/*_report.py)
install(FILES ${DRONEGAME_REPORTS} ${CMAKE_SOURCE_DIR}/scripts/run_files.py DESTINATION share/dronegame/scripts)
# (and the Slurm array job docs/config.md describes: under Slurm it finds an installed tree's
# dronegame on PATH, or DRONEGAME)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/scripts/slurm_sweep.sh DESTINATION share/dronegame/scripts)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/img DESTINATION share/doc/dronegame)
# (with the pages they link to: method-notes.md, table1.md, baselines.md, performance.md, history.md)
install(FILES ${CMAKE_SOURCE_DIR}/docs/method.md ${CMAKE_SOURCE_DIR}/docs/method-notes.md
  ${CMAKE_SOURCE_DIR}/docs/config.md ${CMAKE_SOURCE_DIR}/docs/outputs.md ${CMAKE_SOURCE_DIR}/docs/distributed.md
  ${CMAKE_SOURCE_DIR}/docs/comm.md ${CMAKE_SOURCE_DIR}/docs/table1.md ${CMAKE_SOURCE_DIR}/docs/baselines.md
  ${CMAKE_SOURCE_DIR}/docs/performance.md ${CMAKE_SOURCE_DIR}/docs/history.md DESTINATION share/doc/dronegame)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(DRONEGAME_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DRONEGAME_FUZZ)
  add_subdirectory(fuzz)
endif()
