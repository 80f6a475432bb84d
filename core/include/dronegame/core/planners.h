#pragma once
// The registry of planning algorithms (YAML key planner.algorithm). A new algorithm is a folder
// core/planners/<name>/ with its DronePlanner and Schedule (planner.h) and one entry in
// core/src/planners.cc; nothing else changes (the world, the monitor and the messages carry any
// algorithm's rounds).

#include <span>
#include <string>

#include "dronegame/core/planner.h"

namespace dronegame {

/// Every registered algorithm, in the registry's order.
std::span<const PlannerAlgorithm> PlannerAlgorithms();
/// The algorithm of that name, or nullptr.
const PlannerAlgorithm* FindPlannerAlgorithm(const std::string& name);
/// The names, comma-separated (for messages).
std::string PlannerAlgorithmNames();

}  // namespace dronegame
