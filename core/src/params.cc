#include "dronegame/core/params.h"

#include <cmath>

namespace dronegame {

bool GameParams::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(horizon_s > 0.0) || !(step_s > 0.0)) return fail("horizon_s and step_s must be > 0");
  if (std::fabs(horizon_s / step_s - steps()) > 1e-9 * steps() || steps() < 1)
    return fail("horizon_s must be a whole multiple of step_s");
  if (!(d0_m > 0.0) || !(d1_m > 0.0)) return fail("d0_m and d1_m must be > 0");
  if (!(alpha >= 0.0) || !(beta0 >= 0.0) || !(beta1 >= 0.0) || !(v0_mps >= 0.0) ||
      !(discount >= 0.0))
    return fail("alpha, beta0, beta1, v0_mps and discount must be >= 0");
  if (!(accel_max_mps2 > 0.0)) return fail("accel_max_mps2 must be > 0 (inf: unbounded)");
  if (!(proximity_cutoff_d0 > 0.0) || !std::isfinite(proximity_cutoff_d0))
    return fail("proximity_cutoff_d0 must be finite and > 0");
  if (!(arrival_radius_m > 0.0)) return fail("arrival_radius_m must be > 0");
  return true;
}

const char* ToString(ProximityGradient g) {
  return g == ProximityGradient::kAsWritten ? "as_written" : "paper_tables";
}

const char* ToString(PredictionModel m) { return m == PredictionModel::kEuler ? "euler" : "exact"; }

}  // namespace dronegame
