#pragma once
// The linear programs of optimal reciprocal collision avoidance in 3-D (van den Berg, Guy, Lin and
// Manocha, "Reciprocal n-body collision avoidance", 2011, sections 5.2-5.3; the algorithm of
// RVO2-3D's linearProgram1-4, in double precision): the new velocity is the one closest to the preferred velocity inside the speed sphere
// |v| <= max_speed that satisfies every half-space (v - point) . normal >= 0; when no velocity
// does, the one that minimises the largest violation of the half-spaces from `hard` on (those
// before are never relaxed: the ground's and the obstacles').

#include <vector>

#include "dronegame/core/types.h"

namespace dronegame::orca {

/// The half-space (v - point) . normal >= 0 of velocities (normal: unit).
struct HalfSpace {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
};

/// The velocity closest to `preferred` (or, with `direction`, furthest along the unit vector
/// `preferred`) within the sphere of radius `max_speed` that satisfies every half-space; returns
/// the number of half-spaces when it exists, else the index of the first that could not be
/// satisfied (*out then satisfies the ones before it).
int Solve(const std::vector<HalfSpace>& halfspaces, double max_speed, const Vec3& preferred,
          bool direction, Vec3* out);

/// The velocity within the sphere that minimises the largest violation of the half-spaces from
/// index `hard` on, satisfying those before `hard` (as far as they are compatible). Start *out
/// from Solve's result; `first_failed` is Solve's return value.
void SolveInfeasible(const std::vector<HalfSpace>& halfspaces, int hard, int first_failed,
                     double max_speed, Vec3* out);

/// Solve, then SolveInfeasible when needed: the velocity ORCA chooses.
Vec3 NewVelocity(const std::vector<HalfSpace>& halfspaces, int hard, double max_speed,
                 const Vec3& preferred);

}  // namespace dronegame::orca
