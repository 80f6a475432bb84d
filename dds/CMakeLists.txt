# The thin Fast DDS adapter shared by the world, planner, monitor and launcher.
add_library(dronegame_dds src/convert.cc src/members.cc src/node.cc src/planner_pool.cc src/ports.cc src/security.cc src/protocol.cc)
add_library(dronegame::dds ALIAS dronegame_dds)
target_include_directories(dronegame_dds PUBLIC include)
target_link_libraries(dronegame_dds PUBLIC dronegame::msgs dronegame::core PRIVATE dronegame_warnings)

# The default participant profile and the topics' QoS, next to the binaries (node.cc).
foreach(xml loopback.xml qos.xml)
  configure_file(${CMAKE_SOURCE_DIR}/configs/dds/${xml} ${CMAKE_BINARY_DIR}/share/dronegame/dds/${xml} COPYONLY)
endforeach()

# The DDS Security material script (`swarm.security: on`), next to the binaries likewise.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/security/make-run-keys.sh
  ${CMAKE_BINARY_DIR}/share/dronegame/security/make-run-keys.sh COPYONLY)
