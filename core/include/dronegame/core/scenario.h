#pragma once
// The experiments of docs/method.md section 5, generated from a seed.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dronegame/core/desired_velocity.h"
#include "dronegame/core/obstacles.h"
#include "dronegame/core/params.h"
#include "dronegame/core/types.h"

namespace dronegame {

enum class ScenarioKind { kOneOnOne, kHeadOn, kCrossing, kBottleneck };
const char* ToString(ScenarioKind k);

struct ScenarioSpec {
  ScenarioKind kind = ScenarioKind::kHeadOn;
  /// Number of drones, >= 1 (exactly 2 for one-on-one; split in halves between the groups).
  int drones = 100;
  /// Seed of every random draw of the scenario.
  std::uint64_t seed = 1;
  /// Smallest distance between two drones drawn in a box [m], >= 0 (reject and redraw).
  double min_separation_m = 0.0;
  /// One-on-one: start positions perturbed in x and y uniformly within +-this [m], >= 0.
  double perturbation_m = 0.05;
  /// One-on-one: distance between the two starts [m], > 0.
  double start_distance_m = 10.0;
  /// Flight level of one-on-one and the boxes' centre height [m], > 0.
  double altitude_m = 1.0;
  /// The ground plane z = 0 is an obstacle.
  bool ground = true;
  /// Group scenarios: each group's box along its direction of travel, across it (horizontal)
  /// and in height [m], > 0 (docs/method.md: 5 x 2 x 1). The boxes' inner faces stay 10 m from the
  /// reference plane, so the gap between the groups does not depend on the box length.
  double box_length_m = 5.0;
  double box_width_m = 2.0;
  double box_height_m = 1.0;
  /// Group scenarios: grow the boxes' length and width by sqrt(drones / 100) each (never
  /// shrink), so that any number of drones starts as sparse as 100 do in the given boxes.
  bool keep_density = false;
  /// Bottleneck: cylinder radius [m] and the width of the passage between them [m], > 0.
  double cylinder_radius_m = 2.0;
  double passage_m = 1.0;
};

/// The plane whose crossing defines passage: axis 0 is x = 0, axis 1 is y = 0.
struct DroneSetup {
  DroneState initial;
  DesiredVelocity desired;
  int group = 0;
  int plane_axis = 0;
};

struct Scenario {
  std::vector<DroneSetup> drones;
  Obstacles obstacles;
  std::uint64_t seed = 0;  ///< the spec's seed (the fault model draws from it too)
};

/// Builds the scenario. Throws InputError when it cannot be built (for instance a box that cannot
/// hold that many drones at the minimum separation). Of `game` it reads v0_mps alone (a sweep
/// checks each scenario once on that ground: ExpandSweep, io/src/sweep.cc).
Scenario MakeScenario(const ScenarioSpec& spec, const GameParams& game);

/// A group scenario's start box as built: length along travel, width across, height [m]
/// (box_length_m and box_width_m grown by sqrt(drones / 100) with keep_density; summary.json
/// `start_box_m`, since the config holds the keys as given).
Vec3 StartBoxSize(const ScenarioSpec& spec);

/// The project's portable RNG: std::mt19937_64 (its sequence is fixed by the standard) with our
/// own mapping to [0, 1), since the standard distributions differ between libraries.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// 53 random bits mapped to [0, 1).
  double Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace dronegame
