add_executable(dronegame-planner planner_main.cc)
target_link_libraries(dronegame-planner PRIVATE dronegame::dds dronegame::io dronegame::core dronegame_warnings)
