#include "dronegame/core/planners.h"

#include <memory>

#include "../planners/constant_velocity/constant_velocity_planner.h"
#include "../planners/game/game_planner.h"
#include "../planners/orca/orca_planner.h"
#include "../planners/reactive/reactive.h"
#include "../planners/social_force/social_force_planner.h"

namespace dronegame {

std::span<const PlannerAlgorithm> PlannerAlgorithms() {
  static const PlannerAlgorithm kAlgorithms[] = {
      {"game", "the differential game's best responses, negotiated as solver.method says", 0,
       [](const PlannerSetup& s, int) { return std::make_unique<GamePlanner>(s); },
       [](const PlannerSetup& s) { return std::make_unique<GameSchedule>(s); }, /*pipeline_outputs=*/true},
      {"constant_velocity", "toy: steer towards the desired velocity, ignore everyone", 0,
       [](const PlannerSetup& s, int) { return std::make_unique<ConstantVelocityPlanner>(s); },
       [](const PlannerSetup&) { return std::make_unique<NoRoundsSchedule>(); }},
      {"orca", "ORCA in 3-D (van den Berg et al. 2011) on our plant, with the ground and cylinders",
       reactive::ReactivePlanner::kPredictionPoints,
       [](const PlannerSetup& s, int) { return std::make_unique<OrcaPlanner>(s); },
       [](const PlannerSetup& s) { return std::make_unique<reactive::OneRoundSchedule>(s.orca.neighbor_dist_m); }},
      {"social_force", "the social force model (Helbing and Molnar 1995) on our plant",
       reactive::ReactivePlanner::kPredictionPoints,
       [](const PlannerSetup& s, int) { return std::make_unique<SocialForcePlanner>(s); },
       [](const PlannerSetup& s) { return std::make_unique<reactive::OneRoundSchedule>(s.social_force.neighbor_dist_m); }},
  };
  return kAlgorithms;
}

const PlannerAlgorithm* FindPlannerAlgorithm(const std::string& name) {
  for (const PlannerAlgorithm& a : PlannerAlgorithms()) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

std::string PlannerAlgorithmNames() {
  std::string out;
  for (const PlannerAlgorithm& a : PlannerAlgorithms()) out += (out.empty() ? "" : ", ") + a.name;
  return out;
}

}  // namespace dronegame
