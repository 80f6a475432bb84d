#pragma once
// Parameters of the differential game each drone plays (docs/method.md sections 2-4).

#include <cmath>
#include <limits>
#include <string>

namespace dronegame {

/// How the proximity term enters the co-state equation.
enum class ProximityGradient {
  /// The equation as printed (docs/method.md section 3): (beta0 / d0) exp(-d / d0) n_ij. Default.
  kAsWritten,
  /// The scaling that reproduces the paper's Table 1: the 1/d0 factor dropped, i.e. the proximity
  /// weight is beta0 * d0 in the cost and beta0 in the gradient. Cost and gradient stay consistent.
  kPaperTables,
};

/// Which discrete model the planner predicts with. The world always integrates exactly.
enum class PredictionModel {
  kEuler,  ///< explicit Euler, as in the paper: r += h v, v += h u
  kExact,  ///< exact for piecewise-constant acceleration: r += h v + h^2/2 u, v += h u
};

struct GameParams {
  /// Planning horizon T [s], > 0. Longer horizons anticipate earlier; cost is linear in T/h.
  double horizon_s = 5.0;
  /// Horizon grid step h [s], > 0, T/h an integer. Smaller is more accurate and costs more.
  double step_s = 0.1;
  /// Weight of straying from the desired velocity [1/s^2], >= 0.
  double alpha = 1.0;
  /// Weight of proximity to other drones [m^2/s^4, the units of |u|^2], >= 0.
  double beta0 = 10.0;
  /// Length scale R of the proximity term [m], > 0. Larger keeps drones further apart.
  double d0_m = 0.1;
  /// Weight of proximity to obstacles (cylinders, ground), >= 0.
  double beta1 = 1.0;
  /// Length scale of the obstacle term [m], > 0.
  double d1_m = 0.1;
  /// Desired speed v0 [m/s], >= 0.
  double v0_mps = 1.0;
  /// Discount rate eta [1/s], >= 0; 0 is the paper's undiscounted cost.
  double discount = 0.0;
  ProximityGradient proximity_gradient = ProximityGradient::kAsWritten;
  PredictionModel prediction = PredictionModel::kEuler;
  /// Bound on |u| [m/s^2], > 0; infinity (the paper) means unbounded. The bound is part of the
  /// game: the Hamiltonian is minimised over the ball, so the co-state conditions stay exact.
  double accel_max_mps2 = std::numeric_limits<double>::infinity();
  /// Culling: a proximity term is skipped where d_ij > proximity_cutoff_d0 * d0 (and an obstacle
  /// term where d > cutoff * d1). At 12, a skipped term is below exp(-12) = 6e-6 of its value at
  /// contact. Within it a term is its value less its value at the cutoff (continuous there;
  /// docs/method-notes.md item 8). Larger is slower (the work grows with the cube of the cutoff
  /// in a dense group); smaller changes the result.
  double proximity_cutoff_d0 = 12.0;
  /// Towards-target desired velocity: within this distance of the target [m] the desired speed
  /// falls linearly to zero, so drones stop at their target instead of oscillating. > 0.
  double arrival_radius_m = 1.0;

  int steps() const { return static_cast<int>(std::lround(horizon_s / step_s)); }
  /// Weight of the proximity term in the cost (beta0, or beta0 * d0 with kPaperTables).
  double proximity_weight() const {
    return proximity_gradient == ProximityGradient::kAsWritten ? beta0 : beta0 * d0_m;
  }
  /// Checks the cross-field invariants (ranges are checked when a config is read).
  bool IsValid(std::string* why) const;
};

const char* ToString(ProximityGradient g);
const char* ToString(PredictionModel m);

}  // namespace dronegame
