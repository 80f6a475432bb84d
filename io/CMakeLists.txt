# Adapters to files: strict YAML configs, JSON and CSV outputs. The only users of yaml-cpp.
add_library(dronegame_io
  src/config.cc
  src/json.cc
  src/output_sinks.cc
  src/run_dir.cc
  src/run_output.cc
  src/sweep.cc
  src/manifest.cc
  ${DRONEGAME_VERSION_CC}
)
add_dependencies(dronegame_io dronegame_version)
add_library(dronegame::io ALIAS dronegame_io)
target_include_directories(dronegame_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dronegame_io PUBLIC dronegame::core PRIVATE yaml-cpp Threads::Threads dronegame_warnings)
