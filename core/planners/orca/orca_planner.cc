#include "orca_planner.h"

#include <cmath>

#include <Eigen/Geometry>

namespace dronegame {

Vec3 AxisPerpendicular(const Vec3& axis) {
  // Horizontal where the axis is not near vertical; odd in the axis, as the pair's reciprocity
  // needs (-axis gives the opposite vector).
  const Vec3 h = axis.cross(Vec3::UnitZ());
  const double h_len = h.norm();
  if (h_len > 0.1) return h / h_len;
  const Vec3 x = axis.cross(Vec3::UnitX());
  return x / x.norm();
}

orca::HalfSpace ReciprocalHalfSpace(const Vec3& rel_p, const Vec3& rel_v, const Vec3& v, double r,
                                    double tau, double dt) {
  // The velocity obstacle: relative velocities that bring the two within r before tau, a cone
  // from the origin around rel_p truncated by the sphere of radius r / tau at rel_p / tau. u is
  // the smallest change of the relative velocity that leaves it; each drone takes half of it.
  const double dist_sq = rel_p.squaredNorm();
  const double r_sq = r * r;
  Vec3 n, u;
  if (dist_sq > r_sq) {
    const Vec3 w = rel_v - rel_p / tau;  // from the truncation sphere's centre
    const double w_sq = w.squaredNorm();
    const double along = w.dot(rel_p);
    if (along < 0.0 && along * along > r_sq * w_sq) {
      // Nearest to the truncation sphere.
      const double w_len = std::sqrt(w_sq);
      n = w / w_len;
      u = (r / tau - w_len) * n;
    } else {
      // Nearest to the cone's side: the relative velocity's component off the cone axis.
      const double a = dist_sq;
      const double b = rel_p.dot(rel_v);
      const double c = rel_v.squaredNorm() - rel_p.cross(rel_v).squaredNorm() / (dist_sq - r_sq);
      const double t = (b + std::sqrt(std::max(0.0, b * b - a * c))) / a;
      const Vec3 ww = rel_v - t * rel_p;
      const double ww_len = ww.norm();
      if (ww_len > 1e-9 * rel_v.norm()) {
        n = ww / ww_len;
        u = (r * t - ww_len) * n;
      } else {
        // The relative velocity on the cone's axis (a head-on approach): every side of the cone
        // is as near, and ww's direction is rounding noise. Leave through the side towards
        // AxisPerpendicular(rel_p), whose normal there is tilted back against the axis; the
        // other drone's rel_p is -rel_p, so its choice is the opposite side, reciprocally.
        const double dist = std::sqrt(dist_sq);
        const Vec3 axis = rel_p / dist;
        const double sin_half = r / dist;
        n = std::sqrt(1.0 - sin_half * sin_half) * AxisPerpendicular(axis) - sin_half * axis;
        u = (r * t) * n;
      }
    }
  } else {
    // Overlapping already: leave within one control period.
    const Vec3 w = rel_v - rel_p / dt;
    const double w_len = w.norm();
    n = w_len > 0.0 ? Vec3(w / w_len) : Vec3(-rel_p.normalized());
    u = (r / dt - w_len) * n;
  }
  return {v + 0.5 * u, n};
}

void OrcaPlanner::HalfSpaces(const std::vector<reactive::Neighbour>& neighbours,
                             std::vector<orca::HalfSpace>* out, int* hard) const {
  const OrcaOptions& o = setup_.orca;
  const Vec3& p = x0_.p_world;
  const Vec3& v = x0_.v_world;
  const double dt = setup_.period_steps * setup_.game.step_s;
  out->clear();
  // The ground z = 0: the drone's bottom may come down to it within the obstacle horizon, no
  // faster: v_z >= -(z - r) / tau_o. A cylinder likewise along its outward normal.
  const double tau_o = o.time_horizon_obstacles_s;
  const Obstacles& obs = setup_.obstacles;
  // Obstacle k's outward normal and the drone's gap to it, false where it sets no constraint.
  const auto plane = [&](int k, Vec3* normal, double* gap) {
    if (!reactive::Surface(obs, k, p, gap, normal)) return false;
    *gap -= o.radius_m;
    const bool ground = obs.ground_plane && k == 0;
    return ground || *gap <= o.neighbor_dist_m;  // (a far cylinder: none)
  };
  int inside = 0;
  Vec3 normal;
  double gap;
  for (int k = 0; k < obs.count(); ++k) inside += plane(k, &normal, &gap) && gap < 0.0;
  // (v - point) . normal >= 0 with point = -(gap / tau_o) normal; inside (gap < 0): get out
  // within one control period, at most at 0.9 max_speed / sqrt(m) for m planes it is inside
  // of, so that the never-relaxed planes stay satisfiable together within the speed sphere
  // (inside the ground and a cylinder, normals at right angles: their sum times that speed
  // meets both at 0.9 max_speed).
  const double cap = 0.9 * o.max_speed_mps / std::sqrt(std::max(1, inside));
  for (int k = 0; k < obs.count(); ++k) {
    if (!plane(k, &normal, &gap)) continue;
    const double speed = gap >= 0.0 ? gap / tau_o : std::max(gap / dt, -cap);
    out->push_back({-speed * normal, normal});
  }
  *hard = static_cast<int>(out->size());
  for (const reactive::Neighbour& nb : neighbours) {
    const orca::HalfSpace h =
        ReciprocalHalfSpace(nb.p - p, v - nb.v, v, 2.0 * o.radius_m, o.time_horizon_s, dt);
    // Two drones at one point with one velocity have no direction to part along: skip the pair
    // this period (a zero normal would be a constraint on nothing).
    if (h.normal.squaredNorm() > 0.5 && h.point.allFinite()) out->push_back(h);
  }
}

Vec3 OrcaPlanner::Velocity(const std::vector<reactive::Neighbour>& neighbours) const {
  std::vector<orca::HalfSpace> h;
  int hard = 0;
  HalfSpaces(neighbours, &h, &hard);
  const GameParams& g = setup_.game;
  Vec3 preferred = desired_.At(x0_.p_world, g.v0_mps, g.arrival_radius_m);
  return orca::NewVelocity(h, hard, setup_.orca.max_speed_mps, preferred);
}

RoundReport OrcaPlanner::Play(std::span<const OpponentView> opponents, const RoundRequest&) {
  const OrcaOptions& o = setup_.orca;
  const std::vector<reactive::Neighbour> nb =
      reactive::Nearest(x0_.p_world, opponents, setup_.game.step_s, o.neighbor_dist_m, o.max_neighbors);
  const Vec3 v_new = Velocity(nb);
  const double dt = setup_.period_steps * setup_.game.step_s;
  return Apply((v_new - x0_.v_world) / dt);
}

}  // namespace dronegame
