add_executable(dronegame main.cc)
target_compile_definitions(dronegame PRIVATE DRONEGAME_VERSION="${PROJECT_VERSION}"
  DRONEGAME_GIT_COMMIT="${DRONEGAME_GIT_COMMIT}")
target_link_libraries(dronegame PRIVATE dronegame::core dronegame::io Threads::Threads dronegame_warnings)
