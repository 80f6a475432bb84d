#pragma once
// The social force model (planner.algorithm: social_force): Helbing and Molnar 1995, in the
// circular exponential form of Helbing, Farkas and Vicsek 2000 with Helbing's anisotropy, on our plant
// (planner.h SocialForceOptions): a driving term towards the desired velocity with relaxation
// time tau, exponential repulsion from each neighbour within reach weighted by the anisotropy
// w(phi) (phi: between the drone's heading and the neighbour), and from the ground and the
// cylinders; the sum, clipped to game.accel_max_mps2, held over the control period.

#include "../reactive/reactive.h"

namespace dronegame {

class SocialForcePlanner final : public reactive::ReactivePlanner {
 public:
  explicit SocialForcePlanner(const PlannerSetup& setup) : ReactivePlanner(setup) {}
  RoundReport Play(std::span<const OpponentView> opponents, const RoundRequest& request) override;
  std::unique_ptr<DronePlanner> Clone() const override { return std::make_unique<SocialForcePlanner>(*this); }
  void CopyStateFrom(const DronePlanner& other) override { *this = dynamic_cast<const SocialForcePlanner&>(other); }
  /// The acceleration the model asks for against these neighbours (before the clip).
  Vec3 Acceleration(const std::vector<reactive::Neighbour>& neighbours) const;
};

}  // namespace dronegame
