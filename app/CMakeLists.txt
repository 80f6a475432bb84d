add_executable(dronegame main.cc launcher.cc)
target_link_libraries(dronegame PRIVATE dronegame::core dronegame::io dronegame::dds Threads::Threads dronegame_warnings)
# The launcher starts these from its own directory.
add_dependencies(dronegame dronegame-world dronegame-planner dronegame-monitor)
