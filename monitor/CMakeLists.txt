add_executable(dronegame-monitor monitor_main.cc)
target_link_libraries(dronegame-monitor PRIVATE dronegame::dds dronegame::io dronegame::core dronegame_warnings)
