add_executable(dronegame main.cc launcher.cc)
target_link_libraries(dronegame PRIVATE dronegame::core dronegame::io dronegame::dds Threads::Threads dronegame_warnings)
# The launcher starts these from its own directory.
add_dependencies(dronegame dronegame-world dronegame-planner dronegame-monitor)
# The Python helpers of `dronegame plot` and `dronegame view`, next to the binaries.
foreach(script plot.py view.py run_files.py)
  configure_file(${CMAKE_SOURCE_DIR}/scripts/${script} ${CMAKE_BINARY_DIR}/share/dronegame/${script} COPYONLY)
endforeach()
# The run browser's assets (`dronegame view`): the page template and script, and three.js as
# installed from the npm registry by scripts/install-deps.sh (npm ci in viewer/).
foreach(asset template.html viewer.js)
  configure_file(${CMAKE_SOURCE_DIR}/viewer/${asset} ${CMAKE_BINARY_DIR}/share/dronegame/viewer/${asset} COPYONLY)
endforeach()
set(THREE_JS ${CMAKE_SOURCE_DIR}/viewer/node_modules/three/build/three.min.js)
if(EXISTS ${THREE_JS})
  configure_file(${THREE_JS} ${CMAKE_BINARY_DIR}/share/dronegame/viewer/three.min.js COPYONLY)
  file(READ ${CMAKE_SOURCE_DIR}/viewer/node_modules/three/package.json THREE_PACKAGE)
  string(JSON THREE_VERSION GET "${THREE_PACKAGE}" version)
  file(WRITE ${CMAKE_BINARY_DIR}/share/dronegame/viewer/three.version "${THREE_VERSION}\n")
else()
  message(WARNING "viewer/node_modules/three is missing: `dronegame view` will say so (scripts/install-deps.sh installs it)")
endif()
