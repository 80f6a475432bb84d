add_executable(dronegame main.cc launcher.cc)
target_compile_definitions(dronegame PRIVATE DRONEGAME_VERSION="${PROJECT_VERSION}"
  DRONEGAME_GIT_COMMIT="${DRONEGAME_GIT_COMMIT}")
target_link_libraries(dronegame PRIVATE dronegame::core dronegame::io dronegame::dds Threads::Threads dronegame_warnings)
# The launcher starts these from its own directory.
add_dependencies(dronegame dronegame-world dronegame-planner dronegame-monitor)
