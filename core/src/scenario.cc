#include "dronegame/core/scenario.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "dronegame/core/error.h"

namespace dronegame {

const char* ToString(ScenarioKind k) {
  switch (k) {
    case ScenarioKind::kOneOnOne: return "oneonone";
    case ScenarioKind::kHeadOn: return "headon";
    case ScenarioKind::kCrossing: return "crossing";
    case ScenarioKind::kBottleneck: return "bottleneck";
  }
  return "?";
}

namespace {

constexpr int kDrawsPerDrone = 10000;
constexpr double kMinCell_m = 1e-6;

/// The drones placed so far, by cell of a grid of min_sep (or more): a new position need only be tested
/// against the 27 cells around its own (linear in the drone count, where testing every placed
/// drone made 50,000 drones take minutes). The same decisions as that test, so the same starts.
class PlacedGrid {
 public:
  explicit PlacedGrid(double cell) : cell_(cell) {}
  void Add(const Vec3& p) { cells_[Key(Cell(p))].push_back(p); }
  /// Whether some placed position is closer to p than `sep` (sep <= the cell size).
  bool Near(const Vec3& p, double sep) const {
    const double sep2 = sep * sep;
    const std::array<long long, 3> c = Cell(p);
    for (long long dx = -1; dx <= 1; ++dx) {
      for (long long dy = -1; dy <= 1; ++dy) {
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (const Vec3& q : it->second) {
            if ((p - q).squaredNorm() < sep2) return true;
          }
        }
      }
    }
    return false;
  }

 private:
  std::array<long long, 3> Cell(const Vec3& p) const {
    // Clamped: with a tiny min_sep a coordinate's cell index would overflow a long long (the
    // clamped cells gather far positions into one bucket, more distances tested, none missed).
    const auto index = [&](double v) {
      return static_cast<long long>(std::clamp(std::floor(v / cell_), -4.0e18, 4.0e18));
    };
    return {index(p.x()), index(p.y()), index(p.z())};
  }
  static std::uint64_t Key(const std::array<long long, 3>& c) {
    // 21 bits per axis. Cells that wrap onto one key share a bucket: more distances tested,
    // never a near position missed (its cell is one of the 27 keys asked for).
    const auto bits = [](long long v) { return static_cast<std::uint64_t>(v) & ((1ull << 21) - 1); };
    return bits(c[0]) | (bits(c[1]) << 21) | (bits(c[2]) << 42);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells_;
};

/// Draws `count` positions uniformly in the box centre +- half, at least min_sep from each other
/// and from those already in *placed.
void FillBox(const Vec3& centre, const Vec3& half, int count, double min_sep, Rng* rng,
             std::vector<Vec3>* placed) {
  // (min_sep 0: every position is far enough, as the test p - q < 0 never holds)
  std::optional<PlacedGrid> grid;
  if (min_sep > 0.0) {
    // Cells of at least 1 um: a cell only has to be as large as min_sep, and cells of a tiny
    // min_sep (1e-300) put every position into the one clamped cell, tested against all the
    // others (6.5 s to place 100,000 drones).
    grid.emplace(std::max(min_sep, kMinCell_m));
    for (const Vec3& q : *placed) grid->Add(q);
  }
  for (int n = 0; n < count; ++n) {
    bool ok = false;
    Vec3 p;
    for (int draw = 0; draw < kDrawsPerDrone && !ok; ++draw) {
      for (int a = 0; a < 3; ++a) p[a] = rng->Uniform(centre[a] - half[a], centre[a] + half[a]);
      ok = !grid || !grid->Near(p, min_sep);
    }
    if (!ok) {
      std::ostringstream m;
      m << "scenario.min_separation_m: cannot place " << count << (count == 1 ? " drone" : " drones") << " in a "
        << 2 * half.x() << " x " << 2 * half.y() << " x " << 2 * half.z()
        << " m box at least " << min_sep << " m apart (drone " << n + 1 << " found no place in "
        << kDrawsPerDrone << " draws); lower scenario.min_separation_m or scenario.drones";
      throw InputError(m.str());
    }
    placed->push_back(p);
    if (grid) grid->Add(p);
  }
}

void AddGroup(const Vec3& centre, const Vec3& half, int count, const Vec3& e0, int group,
              int plane_axis, double min_sep, Rng* rng, Scenario* s) {
  std::vector<Vec3> all;
  all.reserve(s->drones.size() + count);
  for (const DroneSetup& d : s->drones) all.push_back(d.initial.p_world);
  const std::size_t first = all.size();
  FillBox(centre, half, count, min_sep, rng, &all);
  for (std::size_t k = first; k < all.size(); ++k) {
    DroneSetup d;
    d.initial.p_world = all[k];
    d.initial.v_world = Vec3::Zero();  // docs/method.md: initial speed 0
    d.desired = DesiredVelocity::Direction(e0);
    d.group = group;
    d.plane_axis = plane_axis;
    s->drones.push_back(d);
  }
}

}  // namespace

Vec3 StartBoxSize(const ScenarioSpec& spec) {
  const double grow = spec.keep_density ? std::sqrt(std::max(1.0, spec.drones / 100.0)) : 1.0;
  return Vec3(spec.box_length_m * grow, spec.box_width_m * grow, spec.box_height_m);
}

Scenario MakeScenario(const ScenarioSpec& spec, const GameParams& game) {
  Scenario s;
  s.obstacles.ground_plane = spec.ground;
  s.seed = spec.seed;
  Rng rng(spec.seed);
  const double z = spec.altitude_m;
  // Each group's box: length along travel, width across, height; inner faces 10 m from the plane.
  const Vec3 box = StartBoxSize(spec);
  const double length = box.x(), width = box.y();
  const Vec3 box_half(0.5 * length, 0.5 * width, 0.5 * spec.box_height_m);  // along x
  const double centre = 10.0 + 0.5 * length;  // 12.5 for the 5 m boxes of docs/method.md
  const int first_half = spec.drones / 2 + spec.drones % 2;
  const int second_half = spec.drones / 2;
  switch (spec.kind) {
    case ScenarioKind::kOneOnOne: {
      if (spec.drones != 2) throw InputError("scenario.drones: one-on-one needs exactly 2 drones");
      const double h = 0.5 * spec.start_distance_m;
      const double p = spec.perturbation_m;
      for (int i = 0; i < 2; ++i) {
        const double sign = i == 0 ? -1.0 : 1.0;
        DroneSetup d;
        d.initial.p_world = Vec3(sign * h + rng.Uniform(-p, p), rng.Uniform(-p, p), z);
        const Vec3 target(-sign * h, 0.0, z);  // the other's (unperturbed) start
        d.desired = DesiredVelocity::Target(target);
        d.initial.v_world = game.v0_mps * d.desired.UnitAt(d.initial.p_world);
        d.group = i;
        d.plane_axis = 0;
        s.drones.push_back(d);
      }
      break;
    }
    case ScenarioKind::kBottleneck: {
      const double cy = spec.cylinder_radius_m + 0.5 * spec.passage_m;
      s.obstacles.cylinders.push_back({0.0, -cy, spec.cylinder_radius_m});
      s.obstacles.cylinders.push_back({0.0, cy, spec.cylinder_radius_m});
      [[fallthrough]];
    }
    case ScenarioKind::kHeadOn:
      AddGroup(Vec3(-centre, 0.0, z), box_half, first_half, Vec3::UnitX(), 0, 0,
               spec.min_separation_m, &rng, &s);
      AddGroup(Vec3(centre, 0.0, z), box_half, second_half, -Vec3::UnitX(), 1, 0,
               spec.min_separation_m, &rng, &s);
      // A start inside a cylinder is refused, as a box reaching into the ground is (the
      // cylinders grow towards the boxes with cylinder_radius_m).
      for (std::size_t i = 0; i < s.drones.size(); ++i) {
        for (const Cylinder& c : s.obstacles.cylinders) {
          Vec3 grad;
          if (SignedDistance(c, s.drones[i].initial.p_world, &grad) < 0.0) {
            std::ostringstream m;
            const Vec3& p = s.drones[i].initial.p_world;
            m << "scenario.cylinder_radius_m: drone " << i << " would start inside the cylinder at y = " << c.y_m
              << " m (x = " << p.x() << ", y = " << p.y() << "; scenario.cylinder_radius_m " << spec.cylinder_radius_m
              << ", scenario.passage_m " << spec.passage_m << "): lower the radius or widen the passage";
            throw InputError(m.str());
          }
        }
      }
      break;
    case ScenarioKind::kCrossing: {
      // Group 0 flies along -y (top to bottom) and passes y = 0; group 1 along -x, passing x = 0.
      // Their boxes' nearest corners, (w/2, face) and (face, w/2), are sqrt 2 (face - w/2) apart:
      // with keep_density the inner faces move out by the width's growth / 2, so that the gap
      // between the groups stays as at 100 drones (it shrank, and above ~10,000 drones the boxes
      // overlapped).
      const double face = 10.0 + 0.5 * (width - spec.box_width_m);
      // (face - w/2 = 10 - box_width_m / 2: boxes 20 m wide or more would meet or overlap, the
      // groups starting mixed)
      if (spec.box_width_m >= 20.0) {
        std::ostringstream m;
        m << "scenario.box_width_m: " << spec.box_width_m << " m: the crossing groups' boxes would meet (their inner "
          << "faces are 10 m from the planes, so their nearest corners sqrt 2 (10 - box_width_m / 2) apart): at most "
          << "just under 20 m";
        throw InputError(m.str());
      }
      const double crossing_centre = face + 0.5 * length;
      AddGroup(Vec3(0.0, crossing_centre, z), Vec3(box_half.y(), box_half.x(), box_half.z()), first_half,
               -Vec3::UnitY(), 0, 1, spec.min_separation_m, &rng, &s);
      AddGroup(Vec3(crossing_centre, 0.0, z), box_half, second_half, -Vec3::UnitX(), 1, 0,
               spec.min_separation_m, &rng, &s);
      break;
    }
  }
  return s;
}

}  // namespace dronegame
