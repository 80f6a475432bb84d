#pragma once
// A second-order best response for one drone (docs/method-notes.md items 2 and 12): minimises the
// discrete cost J_i of cost.h over the drone's controls u_0 .. u_{K-1}, the others' predictions
// fixed, by Newton steps that a backward Riccati recursion computes in O(K) (the iLQR / DDP family
// on a linear model, where the recursion gives the exact Newton step of the quadratic model).
//
//  - Globalised: a projected backtracking line search (Armijo along the projection arc) accepts a
//    step only if it lowers J_i, so J_i decreases at every accepted iteration and the solve cannot
//    diverge. Where the exact Hessian is indefinite (the proximity and cylinder terms curve
//    downwards across the line of sight) the step falls back to the Gauss-Newton part of the
//    Hessian (positive semi-definite), then to a projected gradient step.
//  - The acceleration bound |u_k| <= u_max is handled exactly: iterates are projected onto the
//    ball, and a control on the sphere whose gradient pushes outwards is held to the sphere in the
//    Newton model (its radial component is not a free direction).
//  - The desired velocity v0_i is treated as given, as docs/method.md says and the paper's scheme
//    does. With a fixed direction (every group scenario) J_i is one fixed function. With a target,
//    v0_i(r) is evaluated at the predicted positions and each iteration freezes it at the
//    iterate's; the step then also includes how v0_i turns with r (a non-symmetric term in the
//    linearisation), without which re-freezing oscillates and diverges (the far end of the
//    horizon moves by up to T times a change of v0_i, which turns v0_i back by v0 / distance per
//    metre: a loop gain below -1). The fixed point is the paper scheme's.
//
// No allocation after the first solve of a given horizon.

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "dronegame/core/cost.h"
#include "dronegame/core/desired_velocity.h"
#include "dronegame/core/dynamics.h"
#include "dronegame/core/types.h"

namespace dronegame {

struct NewtonOptions {
  /// Converged when the Newton decrement (the decrease the quadratic model predicts) is below
  /// this, in units of J_i; > 0.
  double tolerance = 1e-9;
  /// Newton iterations at most, >= 1.
  int max_iterations = 50;
  /// Also converged right after a full Newton step (step length 1, not coupled) that the model
  /// predicted to lower J_i by less than this: what remains is of second order in it. 0: off.
  double final_step_tolerance = 0.0;
  /// Use the exact Hessian first (falling back to its Gauss-Newton part where it is indefinite);
  /// false: always the Gauss-Newton part.
  bool exact_hessian = true;
  /// With a towards-target v0_i: re-freeze it at every iterate (the best response, the paper's
  /// fixed point); false: frozen at the starting plan's positions throughout (then J_i is one
  /// fixed function and the decrease is the Nash gap of the starting plan).
  bool refreeze = true;
  /// If the exact Newton decrement at the starting controls is below this, stop there and report
  /// it as the decrease (its second-order estimate; no step is taken). 0: off. The Nash gap of a
  /// plan that is nearly a best response costs one derivative pass instead of a solve.
  double estimate_tolerance = 0.0;
};

struct NewtonResult {
  int iterations = 0;      ///< Newton iterations performed (steps tried, accepted or not)
  bool converged = false;  ///< the decrement fell below the tolerance (or the final Newton step)
  /// No direction could lower J_i though its model predicted a decrease above the tolerance
  /// (not converged; stalled_decrement is that prediction, what may be left of the gap).
  bool stalled = false;
  double stalled_decrement = 0.0;
  /// A stall whose model predicted more than `tolerance` (NaN counts as more): not converged,
  /// and what may be left of the gap (AgentSolver's BestResponse and NashGap).
  bool StalledAbove(double tolerance) const { return stalled && !(stalled_decrement <= tolerance); }
  bool finite = true;      ///< false only if the starting plan's cost was not finite
  /// J_i of the starting and of the returned controls, v0_i frozen at the starting plan's
  /// positions (cost_end <= cost_start unless refreeze moved a towards-target v0_i).
  double cost_start = 0.0;
  double cost_end = 0.0;
  /// The decrease of J_i the solve achieved, >= 0: cost_start - cost_end, and with a re-frozen
  /// towards-target v0_i the larger of that and the same with v0_i frozen at the end's positions.
  double decrease = 0.0;
  /// The decrease is the Newton decrement at the start (NewtonOptions::estimate_tolerance).
  bool estimated = false;
};

class NewtonBestResponse {
 public:
  NewtonBestResponse(const RunningCost& cost, std::shared_ptr<const Dynamics> model);

  /// Minimises J_i over *u (K controls, projected onto the bound first) from x0 against the
  /// opponents; *traj gets the rolled-out plan. `trace`, when given, receives J_i before the
  /// first and after every accepted iteration.
  NewtonResult Solve(const DroneState& x0, const DesiredVelocity& desired,
                     std::span<const OpponentView> opponents, const NewtonOptions& options,
                     std::vector<Vec3>* u, Trajectory* traj, std::vector<double>* trace = nullptr);

  /// J_i of controls u from x0 (desired velocity at the plan's own positions, as EvaluateCost).
  double Cost(const DroneState& x0, const DesiredVelocity& desired,
              std::span<const OpponentView> opponents, const std::vector<Vec3>& u);

  /// How many times the opponents' windows have been built (tests: a plan that moves far has
  /// them built again).
  int window_builds() const { return layout_; }

 private:
  friend class NewtonBestResponseTester;  // tests/best_response_test.cc: the private passes
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Mat63 = Eigen::Matrix<double, 6, 3>;
  using Mat36 = Eigen::Matrix<double, 3, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;

  void Resize(int steps);
  /// Rolls u out from x0 into (p, v).
  void Rollout(const DroneState& x0, const std::vector<Vec3>& u, std::vector<Vec3>* p,
               std::vector<Vec3>* v) const;
  /// Points at the opponents' predictions (checked to cover the horizon grid; not copied: they
  /// must not change until the Solve or Cost that set them returns); their windows are built at
  /// the next CostOf.
  void SetOpponents(std::span<const OpponentView> opponents);
  /// Drops them, and their windows, at the end of the Solve or Cost (the caller's predictions).
  void ForgetOpponents();
  /// Whether the windows hold every pair within the cutoff of plan p: p is within kWindowSlack
  /// of the plan they were built against at every instant.
  bool Covers(const std::vector<Vec3>& p) const;
  /// Each opponent's window against plan p: the instants from the first to the last at which
  /// it comes within the cutoff plus the slack (opponents that never do are left out).
  void BuildWindows(const std::vector<Vec3>& p);
  /// J_i of the rolled-out controls u (positions p, velocities v) against the gathered
  /// opponents, with the desired velocities `frozen` (per state index), or (null) evaluated at p;
  /// *exps (when given) receives each windowed pair's e^{-d/d0} (-1 beyond the cutoff) and
  /// *layout the windows' layout they belong to.
  double CostOf(const std::vector<Vec3>& u, const std::vector<Vec3>& p, const std::vector<Vec3>& v,
                const std::vector<Vec3>* frozen, const DesiredVelocity& desired,
                std::vector<double>* exps, int* layout);
  /// State cost derivatives at every grid index 1..K of the iterate p_: dl/dp, dl/dv, the exact
  /// position Hessian (its positive semi-definite Gauss-Newton part: GaussNewtonHessians) and the
  /// position-velocity block. `exps`: the iterate's from CostOf in the current layout, or null
  /// (then computed here, the windows built again first if they do not cover p_).
  void StateDerivatives(const DesiredVelocity& desired, bool coupled, const double* exps);
  /// The Gauss-Newton position Hessians (hpp_gn_) at the iterate p_ (the Solve asks once per
  /// iterate, when the exact step failed).
  void GaussNewtonHessians();
  /// f(k, n, e/d0, 1/d) for every pair of p_ within the cutoff, window by window (`exps`: the
  /// iterate's in the current layout, or null: computed).
  template <typename PairFn>
  void ForEachPair(const double* exps, PairFn&& f) const;
  /// StateDerivatives' own terms at grid index k (stray, obstacles), after the pairs'.
  void StateTerms(int k, const DesiredVelocity& desired, bool coupled);
  /// The Riccati recursion for the step (ff_, gain_); false if a Q_uu is not positive definite
  /// (uncoupled) or singular (coupled).
  bool NewtonDirection(bool exact_hessian, bool coupled);

  RunningCost cost_;
  std::shared_ptr<const Dynamics> model_;
  int steps_ = -1;
  double u_max_;
  // Iterate and trial: positions, velocities, controls; gradient and step.
  std::vector<Vec3> p_, v_, u_trial_, p_trial_, v_trial_, g_, du_;
  // Desired velocities per state index: frozen for the iteration, and the starting plan's.
  std::vector<Vec3> vd_, vd0_;
  // The starting controls (a towards-target v0_i: for the decrease at the end's v0_i).
  std::vector<Vec3> u_start_;
  // The opponents' windows: only pairs inside them can come within the cutoff of any plan the
  // windows cover. Per opponent its prediction, its instants lo..hi and where its e^{-d/d0}
  // start in the exps arrays; every pair of an instant is visited in opponent order, so the sums
  // are those of a loop over all opponents at each instant.
  struct Window {
    const Vec3* p;
    int lo, hi;
    std::size_t at;
  };
  std::vector<Window> windows_;
  std::vector<const Vec3*> opponents_;
  std::vector<Vec3> window_ref_;  // the plan the windows were built against
  std::size_t pairs_ = 0;         // instants in all windows
  int layout_ = 0;                // counts the window builds
  bool built_ = false;
  // e^{-d/d0} of each windowed pair at the iterate and at the trial, and their layouts.
  std::vector<double> exps_, exps_trial_;
  int exps_layout_ = -1, exps_trial_layout_ = -1;
  // Per state index: the running cost's own terms, then with the proximity terms (CostOf), and
  // the sum of the exact Hessian's tangential terms (StateDerivatives).
  std::vector<double> l_, tangential_;
  // Per state index 1..K: gradient (lp_, lv_), position Hessians (exact and Gauss-Newton), the
  // coupling of the velocity gradient to the position (the velocity block is alpha I).
  std::vector<Vec3> lp_, lv_;
  std::vector<Eigen::Matrix3d> hpp_exact_, hpp_gn_, hvp_;
  std::vector<char> active_;
  // Riccati: feedback gains and feed-forward steps, model Jacobians per step.
  std::vector<Mat36> gain_;
  std::vector<Vec3> ff_;
  std::vector<Mat6> a_;   // the step's Jacobians at the iterate (models other than the double
  std::vector<Mat63> b_;  // integrator, whose structure the solve uses directly)
  const std::vector<Vec3>* u_ = nullptr;
};

}  // namespace dronegame
