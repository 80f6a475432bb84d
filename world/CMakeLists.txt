add_executable(dronegame-world world_main.cc world_shell.cc)
target_link_libraries(dronegame-world PRIVATE dronegame::dds dronegame::io dronegame::core dronegame_warnings)
