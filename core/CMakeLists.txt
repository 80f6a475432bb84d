# The numeric core: standard library and Eigen only.
add_library(dronegame_core
  src/best_response.cc
  src/comm.cc
  src/control_loop.cc
  src/cost.cc
  src/dynamics.cc
  src/error.cc
  src/metrics.cc
  src/obstacles.cc
  src/parallel.cc
  src/params.cc
  src/planner.cc
  src/planners.cc
  src/scenario.cc
  src/simulation.cc
  src/solver.cc
  src/step_pipeline.cc
  src/sweeps.cc
  planners/constant_velocity/constant_velocity_planner.cc
  planners/game/game_planner.cc
  planners/game/joint_solver.cc
  planners/orca/orca_lp.cc
  planners/orca/orca_planner.cc
  planners/reactive/reactive.cc
  planners/social_force/social_force_planner.cc
)
add_library(dronegame::core ALIAS dronegame_core)
target_include_directories(dronegame_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dronegame_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE dronegame_warnings)
