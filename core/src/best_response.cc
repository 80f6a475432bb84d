#include "dronegame/core/best_response.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "dronegame/core/error.h"

namespace dronegame {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Sufficient decrease of the line search (Armijo), and the halvings it tries.
constexpr double kArmijo = 1e-4;
constexpr int kLineSearchSteps = 30;
/// How far (a fraction of the proximity cutoff) a plan may move from the one the opponents'
/// windows were built against before they are built again.
constexpr double kWindowSlack = 0.25;
/// Whether every coefficient is finite, as Eigen's allFinite, without branches (x * 0 is NaN
/// exactly when x is not finite). Kept inline: out of line (the compiler's choice for Eigen's
/// from one build to the next), the Riccati recursion's checks cost 1% of a run's instructions.
template <typename M>
bool Finite(const M& m) {
  double z = 0.0;
  for (Eigen::Index q = 0; q < m.size(); ++q) z += m(q) * 0.0;
  return z == 0.0;
}
/// -m^-1 of a symmetric matrix (its lower triangle read) into ni (row-major), from its six
/// cofactors, only if it is positive definite (Sylvester's criterion on the leading minors) and
/// far from singular; else false.
inline bool NegInverseSymmetric3(const Eigen::Matrix3d& m, double ni[3][3]) {
  const double a = m(0, 0), b = m(1, 0), c = m(2, 0), d = m(1, 1), e = m(2, 1), f = m(2, 2);
  const double scale = std::abs(a + d + f);
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  const double ca = d * f - e * e, cb = c * e - b * f, cc = b * e - c * d;
  const double det = a * ca + b * cb + c * cc;
  if (!(a > 0.0 && a * d - b * b > 0.0 && det > 1e-14 * scale * scale * scale)) return false;
  const double s = -1.0 / det;
  const double cd = a * f - c * c, ce = b * c - a * e, cf = a * d - b * b;
  ni[0][0] = s * ca;
  ni[1][0] = ni[0][1] = s * cb;
  ni[2][0] = ni[0][2] = s * cc;
  ni[1][1] = s * cd;
  ni[2][1] = ni[1][2] = s * ce;
  ni[2][2] = s * cf;
  double z = 0.0;  // (Finite)
  for (int r = 0; r < 3; ++r) z += ni[r][0] * 0.0 + ni[r][1] * 0.0 + ni[r][2] * 0.0;
  return z == 0.0;
}
/// The inverse of a 3x3 matrix; with `definite`, of a symmetric one only if it is positive
/// definite (NegInverseSymmetric3), else only if it is far from singular.
bool Invert3(const Eigen::Matrix3d& m, bool definite, Eigen::Matrix3d* inv) {
  if (definite) {
    double ni[3][3];
    if (!NegInverseSymmetric3(m, ni)) return false;
    for (int r = 0; r < 3; ++r) {
      for (int q = 0; q < 3; ++q) (*inv)(r, q) = -ni[r][q];
    }
    return true;
  }
  const double scale = std::abs(m.trace());
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  if (!(std::abs(m.determinant()) > 1e-12 * scale * scale * scale)) return false;
  *inv = m.inverse();
  return Finite(*inv);
}
/// A control on the sphere |u| = u_max whose gradient pushes outwards: its radial direction n is
/// not free. The model keeps the tangential part (projector I - n n^T) and gives the radial
/// direction a decoupled unit of curvature with no gradient, so the step has no radial part.
void HoldRadial(const Vec3& n, Eigen::Matrix3d* quu, Vec3* qu, Eigen::Matrix<double, 3, 6>* qux) {
  const Eigen::Matrix3d nn = n * n.transpose();
  const Eigen::Matrix3d t = Eigen::Matrix3d::Identity() - nn;
  const double scale = std::abs(quu->trace()) / 3.0;
  *quu = t * (*quu) * t + scale * nn;
  *qu = t * (*qu);
  *qux = t * (*qux);
}
}  // namespace

NewtonBestResponse::NewtonBestResponse(const RunningCost& cost,
                                       std::shared_ptr<const Dynamics> model)
    : cost_(cost), model_(std::move(model)), u_max_(cost.game().accel_max_mps2) {
  DG_CHECK(model_ != nullptr, "no dynamics model");
}

void NewtonBestResponse::Resize(int steps) {
  if (steps == steps_) return;
  steps_ = steps;
  const std::size_t n = static_cast<std::size_t>(steps) + 1;
  for (auto* w : {&p_, &v_, &p_trial_, &v_trial_, &lp_, &lv_, &vd_, &vd0_}) w->assign(n, Vec3::Zero());
  for (auto* w : {&u_trial_, &g_, &du_, &ff_}) w->assign(steps, Vec3::Zero());
  l_.assign(n, 0.0);
  tangential_.assign(n, 0.0);
  hpp_exact_.assign(n, Eigen::Matrix3d::Zero());
  hpp_gn_.assign(n, Eigen::Matrix3d::Zero());
  hvp_.assign(n, Eigen::Matrix3d::Zero());
  active_.assign(steps, 0);
  gain_.assign(steps, Mat36::Zero());
  a_.assign(steps, Mat6::Identity());
  b_.assign(steps, Mat63::Zero());
}

void NewtonBestResponse::Rollout(const DroneState& x0, const std::vector<Vec3>& u,
                                 std::vector<Vec3>* p, std::vector<Vec3>* v) const {
  const double h = cost_.game().step_s;
  DroneState x = x0;
  (*p)[0] = x.p_world;
  (*v)[0] = x.v_world;
  for (int k = 0; k < steps_; ++k) {
    x = model_->Step(x, u[k], h);
    (*p)[k + 1] = x.p_world;
    (*v)[k + 1] = x.v_world;
  }
}

void NewtonBestResponse::SetOpponents(std::span<const OpponentView> opponents) {
  opponents_.clear();
  for (const OpponentView& o : opponents) {
    DG_CHECK(o.p_world->size() == static_cast<std::size_t>(steps_) + 1,
             "an opponent's prediction does not cover the horizon grid");
    opponents_.push_back(o.p_world->data());
  }
  built_ = false;  // windows for these opponents at the next CostOf
}

void NewtonBestResponse::ForgetOpponents() {
  opponents_.clear();
  windows_.clear();
  built_ = false;
}

bool NewtonBestResponse::Covers(const std::vector<Vec3>& p) const {
  if (!built_) return false;
  const double s = kWindowSlack * cost_.cutoff_m();
  const double s2 = s * s;
  for (int k = 1; k <= steps_; ++k) {
    if (!((p[k] - window_ref_[k]).squaredNorm() <= s2)) return false;  // NaN: not covered
  }
  return true;
}

void NewtonBestResponse::BuildWindows(const std::vector<Vec3>& p) {
  const double r = (1.0 + kWindowSlack) * cost_.cutoff_m();
  const double r2 = r * r;
  windows_.clear();
  pairs_ = 0;
  for (const Vec3* o : opponents_) {
    // The first instant from the start and the last from the end (most pairs are near for a
    // stretch of the horizon: neither scan crosses it).
    int lo = 1;
    while (lo <= steps_ && !((o[lo] - p[lo]).squaredNorm() < r2)) ++lo;
    if (lo > steps_) continue;
    int hi = steps_;
    while (hi > lo && !((o[hi] - p[hi]).squaredNorm() < r2)) --hi;
    windows_.push_back({o, lo, hi, pairs_});
    pairs_ += static_cast<std::size_t>(hi - lo + 1);
  }
  window_ref_ = p;
  built_ = true;
  ++layout_;
}

double NewtonBestResponse::CostOf(const std::vector<Vec3>& u, const std::vector<Vec3>& p,
                                  const std::vector<Vec3>& v, const std::vector<Vec3>* frozen,
                                  const DesiredVelocity& desired, std::vector<double>* exps,
                                  int* layout) {
  const GameParams& g = cost_.game();
  const double h = g.step_s;
  const double w = g.proximity_weight(), inv_d0 = 1.0 / g.d0_m;
  const double cutoff_sq = cost_.cutoff_m() * cost_.cutoff_m();
  const double at_cutoff = cost_.proximity_at_cutoff();  // (the term falls to 0 at the cutoff)
  if (!Covers(p)) BuildWindows(p);
  for (int k = 1; k <= steps_; ++k) {
    const Vec3 vd = frozen ? (*frozen)[k] : desired.At(p[k], g.v0_mps, g.arrival_radius_m);
    l_[k] = cost_.OwnValue({p[k], v[k]}, vd);
  }
  // The proximity terms, each e^{-d/d0} kept for the derivatives at this point (-1: culled).
  DG_CHECK((exps == nullptr) == (layout == nullptr), "exps and their layout go together");
  if (exps) {
    exps->resize(pairs_);
    *layout = layout_;
  }
  for (const Window& win : windows_) {
    double* e = exps ? exps->data() + win.at : nullptr;  // e[k - lo]: instant k
    for (int k = win.lo; k <= win.hi; ++k) {
      const double dx = win.p[k].x() - p[k].x(), dy = win.p[k].y() - p[k].y(),
                   dz = win.p[k].z() - p[k].z();
      const double d2 = dx * dx + dy * dy + dz * dz;
      double eq = -1.0;
      if (d2 < cutoff_sq) {
        eq = std::exp(-std::sqrt(d2) * inv_d0);
        l_[k] += w * (eq - at_cutoff);
      }
      if (e) e[k - win.lo] = eq;
    }
  }
  double j = 0.0;
  for (int k = 0; k < steps_; ++k) {
    j += h * DiscountWeight(g, k) * 0.5 * u[k].squaredNorm();
    j += h * DiscountWeight(g, k + 1) * l_[k + 1];
  }
  return j;
}

double NewtonBestResponse::Cost(const DroneState& x0, const DesiredVelocity& desired,
                                std::span<const OpponentView> opponents,
                                const std::vector<Vec3>& u) {
  Resize(static_cast<int>(u.size()));
  SetOpponents(opponents);
  Rollout(x0, u, &p_trial_, &v_trial_);
  const double j = CostOf(u, p_trial_, v_trial_, nullptr, desired, nullptr, nullptr);
  ForgetOpponents();
  return j;
}

template <typename PairFn>
void NewtonBestResponse::ForEachPair(const double* exps, PairFn&& f) const {
  const GameParams& g = cost_.game();
  const double w = g.proximity_weight();
  const double inv_d0 = 1.0 / g.d0_m;
  const double cutoff_sq = cost_.cutoff_m() * cost_.cutoff_m();
  for (const Window& win : windows_) {
    const double* ew = exps ? exps + win.at : nullptr;  // ew[k - lo]: instant k
    for (int k = win.lo; k <= win.hi; ++k) {
      // exps (the iterate's, from CostOf): -1 where the pair is beyond the cutoff.
      if (ew && ew[k - win.lo] < 0.0) continue;
      const Vec3& p = p_[k];
      const double rx = win.p[k].x() - p.x(), ry = win.p[k].y() - p.y(), rz = win.p[k].z() - p.z();
      const double d2 = rx * rx + ry * ry + rz * rz;
      if (!(d2 < cutoff_sq && d2 > 0.0)) continue;
      const double d = std::sqrt(d2);
      const double inv_d = 1.0 / d;
      const double e = w * (ew ? ew[k - win.lo] : std::exp(-d * inv_d0));
      f(k, rx * inv_d, ry * inv_d, rz * inv_d, e * inv_d0, inv_d);
    }
  }
}

namespace {
/// m += c n n^T, lower triangle (n n^T's products given).
struct Outer {
  double xx, yx, zx, yy, zy, zz;
  Outer(double nx, double ny, double nz)
      : xx(nx * nx), yx(ny * nx), zx(nz * nx), yy(ny * ny), zy(nz * ny), zz(nz * nz) {}
  void AddLower(Eigen::Matrix3d& m, double c) const {
    m(0, 0) += c * xx;
    m(1, 0) += c * yx;
    m(2, 0) += c * zx;
    m(1, 1) += c * yy;
    m(2, 1) += c * zy;
    m(2, 2) += c * zz;
  }
};
/// The lower triangle mirrored into the upper.
void Mirror(Eigen::Matrix3d* m) {
  (*m)(0, 1) = (*m)(1, 0);
  (*m)(0, 2) = (*m)(2, 0);
  (*m)(1, 2) = (*m)(2, 1);
}
}  // namespace

void NewtonBestResponse::StateDerivatives(const DesiredVelocity& desired, bool coupled,
                                          const double* exps) {
  if (!exps && !Covers(p_)) BuildWindows(p_);  // (exps are of the current layout, so of p_)
  for (int k = 1; k <= steps_; ++k) {
    lp_[k].setZero();
    hpp_exact_[k].setZero();  // exact position Hessian
    tangential_[k] = 0.0;     // sum of the exact Hessian's -c (I - n n^T) terms
  }
  // Per pair f = w e^{-d/d0}: grad_p f = (e/d0) n; Hess_p f = (e/d0^2) n n^T - (e/(d0 d)) (I - n n^T)
  // with n the unit vector from i to j. The Hessians are symmetric: their lower triangles are
  // summed here (StateTerms completes them), in multiplications by reciprocals (the divisions'
  // latency was the kernel's cost). The Gauss-Newton part (the radial terms) is summed only
  // when a step asks for it (GaussNewtonHessians).
  const double inv_d0 = 1.0 / cost_.game().d0_m;
  ForEachPair(exps, [&](int k, double nx, double ny, double nz, double slope, double inv_d) {
    const double radial = slope * inv_d0;  // e / d0^2
    const double tang = slope * inv_d;     // e / (d0 d)
    lp_[k] += Vec3(slope * nx, slope * ny, slope * nz);
    Outer(nx, ny, nz).AddLower(hpp_exact_[k], radial + tang);
    tangential_[k] += tang;
  });
  for (int k = 1; k <= steps_; ++k) StateTerms(k, desired, coupled);
}

void NewtonBestResponse::GaussNewtonHessians() {
  // The iterate's exps if the windows are still theirs; else computed (the same values, and
  // the same sums in any windows that cover p_).
  const bool reuse = exps_layout_ == layout_;
  if (!reuse && !Covers(p_)) BuildWindows(p_);
  for (int k = 1; k <= steps_; ++k) hpp_gn_[k].setZero();
  const double inv_d0 = 1.0 / cost_.game().d0_m;
  ForEachPair(reuse ? exps_.data() : nullptr,
              [&](int k, double nx, double ny, double nz, double slope, double /*inv_d*/) {
                Outer(nx, ny, nz).AddLower(hpp_gn_[k], slope * inv_d0);
              });
  const double b1 = cost_.game().beta1, d1 = cost_.game().d1_m, ocut = cost_.obstacle_cutoff_m();
  const Obstacles& obs = cost_.obstacles();
  for (int k = 1; k <= steps_; ++k) {
    const Vec3& p = p_[k];
    Eigen::Matrix3d& hg = hpp_gn_[k];
    Mirror(&hg);
    if (obs.ground_plane && p.z() < ocut) hg(2, 2) += b1 * ObstacleCurvature(p.z(), d1);
    for (const Cylinder& c : obs.cylinders) {
      Vec3 n;
      const double d = SignedDistance(c, p, &n);
      if (!(d < ocut)) continue;
      const Eigen::Matrix3d nn = n * n.transpose();
      hg += (b1 * ObstacleCurvature(d, d1)) * nn;
    }
  }
}

void NewtonBestResponse::StateTerms(int k, const DesiredVelocity& desired, bool coupled) {
  const GameParams& g = cost_.game();
  const Vec3& p = p_[k];
  // Stray: alpha/2 |v0 - v|^2 with v0 given (frozen in vd_): d/dv = -alpha (v0 - v), Hessian
  // alpha I. With `coupled`, the step also sees how v0(r) turns with the position: the
  // linearisation of -alpha (v0(r) - v) in r is -alpha D, D = dv0/dr (hvp_; zero otherwise).
  lv_[k] = -g.alpha * (vd_[k] - v_[k]);
  hvp_[k].setZero();
  if (coupled && desired.mode == DesiredVelocity::Mode::kTarget) {
    const Vec3 d = desired.target_world - p;
    const double dist = d.norm();
    Eigen::Matrix3d jd;
    if (dist > g.arrival_radius_m) {
      const Vec3 e = d / dist;
      jd = -(g.v0_mps / dist) * (Eigen::Matrix3d::Identity() - e * e.transpose());
    } else {
      jd = -(g.v0_mps / g.arrival_radius_m) * Eigen::Matrix3d::Identity();
    }
    hvp_[k] = -g.alpha * jd;
  }
  Vec3& gp = lp_[k];
  Eigen::Matrix3d& he = hpp_exact_[k];
  Mirror(&he);  // the pairs' lower triangle (StateDerivatives)
  he.diagonal().array() -= tangential_[k];
  // The obstacles' terms (their Gauss-Newton part: GaussNewtonHessians).
  const double b1 = g.beta1, d1 = g.d1_m, ocut = cost_.obstacle_cutoff_m();
  const Obstacles& obs = cost_.obstacles();
  // phi' = -ObstacleSlope (cost.h).
  if (obs.ground_plane) {
    const double d = p.z();
    if (d < ocut) {
      gp.z() -= b1 * ObstacleSlope(d, d1);
      he(2, 2) += b1 * ObstacleCurvature(d, d1);
    }
  }
  for (const Cylinder& c : obs.cylinders) {
    Vec3 n;
    double rho;
    const double d = SignedDistance(c, p, &n, &rho);
    if (!(d < ocut)) continue;
    gp -= (b1 * ObstacleSlope(d, d1)) * n;
    const Eigen::Matrix3d nn = n * n.transpose();
    he += (b1 * ObstacleCurvature(d, d1)) * nn;
    if (rho > 0.0) {
      // phi' Hess d, Hess d = (I_xy - n n^T) / rho: negative semi-definite (phi' < 0).
      Eigen::Matrix3d t = -nn;
      t(0, 0) += 1.0;
      t(1, 1) += 1.0;
      he -= (b1 * ObstacleSlope(d, d1) / rho) * t;
    }
  }
}

bool NewtonBestResponse::NewtonDirection(bool exact_hessian, bool coupled) {
  // The linearised optimality system, solved backwards in O(K) (a Riccati recursion): with the
  // adjoint lambda_k = c_k l_k(x_k) + A^T lambda_{k+1} and g_k = c_k u_k + B^T lambda_{k+1},
  // lambda_{k+1} + dlambda_{k+1} = pv + P dx_{k+1}. With L_k = dl_k/dx_k symmetric (uncoupled)
  // this is the DDP / iLQR recursion and the step is the Newton step of the quadratic model.
  const GameParams& g = cost_.game();
  const double h = g.step_s, alpha = g.alpha;
  const std::vector<Eigen::Matrix3d>& hpp = exact_hessian ? hpp_exact_ : hpp_gn_;
  const std::vector<Vec3>& u = *u_;
  auto add_l = [&](int k, double c, Mat6* m, Vec6* v) {
    m->block<3, 3>(0, 0) += c * hpp[k];
    if (coupled) m->block<3, 3>(3, 0) += c * hvp_[k];
    m->block<3, 3>(3, 3).diagonal().array() += c * alpha;
    v->head<3>() += c * lp_[k];
    v->tail<3>() += c * lv_[k];
  };
  Mat6 P = Mat6::Zero();
  Vec6 pv = Vec6::Zero();
  add_l(steps_, h * DiscountWeight(g, steps_), &P, &pv);
  double beta = 0.0;
  if (model_->IsDoubleIntegrator(h, &beta)) {
    // The same recursion in 3x3 blocks, A = [[I, hI], [0, I]], B = [[beta I], [h I]].
    using M3 = Eigen::Matrix3d;
    if (!coupled) {
      // A symmetric model (L_k = dl_k/dx_k symmetric): P stays symmetric, and each step needs
      // only its independent blocks, in plain arrays (Eigen's 3x3 temporaries cost twice the
      // arithmetic here). With PB = [x1; x2] and y = h x1 + x2, Q_ux = B^T P A = [x1^T, y^T],
      // K = [g1, g2] = -Q_uu^-1 Q_ux, and the next P is A^T P A + Q_ux^T K + L_k: its diagonal
      // blocks x1 g1 = -x1 Q_uu^-1 x1^T and y g2 are symmetric and summed as lower triangles.
      // Where the bound is active, K is held to the sphere's tangent plane (T K = K), so
      // Q_ux^T K = (T Q_ux)^T K: the same symmetric form.
      double p11[3][3], p21[3][3], p22[3][3], pr[3], pw[3];
      for (int r = 0; r < 3; ++r) {
        pr[r] = pv(r);
        pw[r] = pv(3 + r);
        for (int q = 0; q < 3; ++q) {
          p11[r][q] = P(r, q);
          p21[r][q] = P(3 + r, q);
          p22[r][q] = P(3 + r, 3 + q);
        }
      }
      const double bb = beta * beta, bh = beta * h, hh = h * h;
      for (int k = steps_ - 1; k >= 0; --k) {
        const double c = h * DiscountWeight(g, k);
        double x1[3][3], x2[3][3], y[3][3];  // P B = [x1; x2], y = h x1 + x2
        for (int r = 0; r < 3; ++r) {
          for (int q = 0; q < 3; ++q) {
            x1[r][q] = beta * p11[r][q] + h * p21[q][r];
            x2[r][q] = beta * p21[r][q] + h * p22[r][q];
            y[r][q] = h * x1[r][q] + x2[r][q];
          }
        }
        // Q_uu = B^T P B + c I from P's blocks (symmetric to the bit), Q_u, Q_ux.
        Eigen::Matrix3d quu;
        for (int r = 0; r < 3; ++r) {
          for (int q = 0; q <= r; ++q) {
            const double v = bb * p11[r][q] + bh * (p21[r][q] + p21[q][r]) + hh * p22[r][q];
            quu(r, q) = v;
            quu(q, r) = v;
          }
          quu(r, r) += c;
        }
        Vec3 qu;
        for (int r = 0; r < 3; ++r) qu(r) = c * u[k](r) + beta * pr[r] + h * pw[r];
        Mat36 qux;
        for (int r = 0; r < 3; ++r) {
          for (int q = 0; q < 3; ++q) {
            qux(r, q) = x1[q][r];
            qux(r, 3 + q) = y[q][r];
          }
        }
        if (active_[k]) HoldRadial(u[k].normalized(), &quu, &qu, &qux);
        double ni[3][3], ff[3], g1[3][3], g2[3][3];  // -Q_uu^-1, the step's feed-forward and gain
        if (!NegInverseSymmetric3(quu, ni)) return false;
        for (int r = 0; r < 3; ++r) {
          ff[r] = ni[r][0] * qu(0) + ni[r][1] * qu(1) + ni[r][2] * qu(2);
          for (int q = 0; q < 3; ++q) {
            g1[r][q] = ni[r][0] * qux(0, q) + ni[r][1] * qux(1, q) + ni[r][2] * qux(2, q);
            g2[r][q] =
                ni[r][0] * qux(0, 3 + q) + ni[r][1] * qux(1, 3 + q) + ni[r][2] * qux(2, 3 + q);
          }
        }
        double z = 0.0;  // NaN exactly when some value is not finite (Finite)
        for (int r = 0; r < 3; ++r) {
          ff_[k](r) = ff[r];
          z += ff[r] * 0.0;
          for (int q = 0; q < 3; ++q) {
            gain_[k](r, q) = g1[r][q];
            gain_[k](r, 3 + q) = g2[r][q];
            z += g1[r][q] * 0.0 + g2[r][q] * 0.0;
          }
        }
        if (!(z == 0.0)) return false;
        if (k == 0) break;
        const Eigen::Matrix3d& l = hpp[k];
        double n21[3][3], n22[3][3];
        for (int r = 0; r < 3; ++r) {
          for (int q = 0; q < 3; ++q) {
            const double s21 = y[r][0] * g1[0][q] + y[r][1] * g1[1][q] + y[r][2] * g1[2][q];
            n21[r][q] = h * p11[r][q] + p21[r][q] + s21;
          }
          for (int q = 0; q <= r; ++q) {
            const double s22 = y[r][0] * g2[0][q] + y[r][1] * g2[1][q] + y[r][2] * g2[2][q];
            const double v = hh * p11[r][q] + h * (p21[r][q] + p21[q][r]) + p22[r][q] + s22;
            n22[r][q] = v;
            n22[q][r] = v;
          }
          n22[r][r] += c * alpha;
        }
        for (int r = 0; r < 3; ++r) {
          for (int q = 0; q <= r; ++q) {
            const double s11 = x1[r][0] * g1[0][q] + x1[r][1] * g1[1][q] + x1[r][2] * g1[2][q];
            const double v = p11[r][q] + s11 + c * l(r, q);
            p11[r][q] = v;
            p11[q][r] = v;
          }
        }
        for (int r = 0; r < 3; ++r) {
          const double w1 = pr[r] + (x1[r][0] * ff[0] + x1[r][1] * ff[1] + x1[r][2] * ff[2]);
          const double w2 = pw[r] + (x2[r][0] * ff[0] + x2[r][1] * ff[1] + x2[r][2] * ff[2]);
          pr[r] = w1 + c * lp_[k](r);
          pw[r] = h * w1 + w2 + c * lv_[k](r);
        }
        std::copy(&n21[0][0], &n21[0][0] + 9, &p21[0][0]);
        std::copy(&n22[0][0], &n22[0][0] + 9, &p22[0][0]);
      }
      return true;
    }
    // The coupled model (a towards-target v0_i re-frozen): P is not symmetric.
    for (int k = steps_ - 1; k >= 0; --k) {
      const double c = h * DiscountWeight(g, k);
      const M3 p11 = P.block<3, 3>(0, 0), p12 = P.block<3, 3>(0, 3);
      const M3 p21 = P.block<3, 3>(3, 0), p22 = P.block<3, 3>(3, 3);
      const M3 x1 = beta * p11 + h * p12, x2 = beta * p21 + h * p22;  // P B
      M3 quu = beta * x1 + h * x2;
      quu.diagonal().array() += c;
      Vec3 qu = c * u[k] + beta * pv.head<3>() + h * pv.tail<3>();
      const M3 pa12 = h * p11 + p12, pa22 = h * p21 + p22;  // P A, right column
      Mat36 qux;
      qux.leftCols<3>() = beta * p11 + h * p21;
      qux.rightCols<3>() = beta * pa12 + h * pa22;
      if (active_[k]) HoldRadial(u[k].normalized(), &quu, &qu, &qux);
      M3 inv;
      if (!Invert3(quu, false, &inv)) return false;
      ff_[k] = -(inv * qu);
      gain_[k] = -(inv * qux);
      if (!Finite(ff_[k]) || !Finite(gain_[k])) return false;
      if (k == 0) break;
      const M3 g1 = gain_[k].leftCols<3>(), g2 = gain_[k].rightCols<3>();
      const M3 m11 = p11 + x1 * g1, m12 = pa12 + x1 * g2;
      const M3 m21 = p21 + x2 * g1, m22 = pa22 + x2 * g2;
      P.block<3, 3>(0, 0) = m11;
      P.block<3, 3>(0, 3) = m12;
      P.block<3, 3>(3, 0) = h * m11 + m21;
      P.block<3, 3>(3, 3) = h * m12 + m22;
      const Vec3 w1 = pv.head<3>() + x1 * ff_[k], w2 = pv.tail<3>() + x2 * ff_[k];
      pv.head<3>() = w1;
      pv.tail<3>() = h * w1 + w2;
      add_l(k, c, &P, &pv);
    }
    return true;
  }
  for (int k = steps_ - 1; k >= 0; --k) {
    const Mat6& A = a_[k];
    const Mat63& B = b_[k];
    const double c = h * DiscountWeight(g, k);
    const Mat63 pb = P * B;
    Eigen::Matrix3d quu = B.transpose() * pb;
    quu.diagonal().array() += c;
    Vec3 qu = c * u[k] + B.transpose() * pv;
    Mat36 qux = B.transpose() * P * A;
    if (active_[k]) HoldRadial(u[k].normalized(), &quu, &qu, &qux);
    Eigen::Matrix3d inv;
    if (!Invert3(quu, !coupled, &inv)) return false;
    ff_[k] = -(inv * qu);
    gain_[k] = -(inv * qux);
    if (!Finite(ff_[k]) || !Finite(gain_[k])) return false;
    if (k == 0) break;  // x_0 is given: nothing is needed there
    const Mat6 at = A.transpose();
    Mat6 pn = at * (P * A + pb * gain_[k]);
    Vec6 pvn = at * (pv + pb * ff_[k]);
    add_l(k, c, &pn, &pvn);
    P = coupled ? pn : Mat6(0.5 * (pn + pn.transpose()));
    pv = pvn;
  }
  return true;
}

NewtonResult NewtonBestResponse::Solve(const DroneState& x0, const DesiredVelocity& desired,
                                       std::span<const OpponentView> opponents,
                                       const NewtonOptions& options, std::vector<Vec3>* u,
                                       Trajectory* traj, std::vector<double>* trace) {
  const GameParams& g = cost_.game();
  const int steps = static_cast<int>(u->size());
  DG_CHECK(steps == g.steps(), "control count does not match the horizon");
  Resize(steps);
  u_ = u;
  const double h = g.step_s;
  for (Vec3& uk : *u) uk = ClampNorm(uk, u_max_);
  Rollout(x0, *u, &p_, &v_);

  NewtonResult r;
  // The desired velocity is given (docs/method.md): at the plan's positions, frozen for each iteration;
  // vd0_ keeps the starting plan's, against which the decrease is measured.
  for (int k = 1; k <= steps_; ++k) vd0_[k] = desired.At(p_[k], g.v0_mps, g.arrival_radius_m);
  vd_ = vd0_;
  const bool target = desired.mode == DesiredVelocity::Mode::kTarget;
  const bool refreeze = options.refreeze && target;
  SetOpponents(opponents);
  r.cost_start = CostOf(*u, p_, v_, &vd0_, desired, &exps_, &exps_layout_);
  if (refreeze) u_start_ = *u;
  if (!std::isfinite(r.cost_start)) {
    r.finite = false;
    r.cost_end = r.cost_start;
  } else {
    double j = r.cost_start;
    for (int it = 0; it < options.max_iterations; ++it) {
      if (refreeze && it > 0) {
        for (int k = 1; k <= steps_; ++k) vd_[k] = desired.At(p_[k], g.v0_mps, g.arrival_radius_m);
      }
      // J_i of the iterate: known from the step that made it unless v0 was re-frozen (the
      // first iterate's is cost_start: vd_ is vd0_ there).
      if (refreeze && it > 0) j = CostOf(*u, p_, v_, &vd_, desired, nullptr, nullptr);
      if (trace && it == 0) trace->push_back(j);
      // exps_ holds the iterate's proximity exponentials (from the start or the accepted trial).
      StateDerivatives(desired, refreeze, exps_layout_ == layout_ ? exps_.data() : nullptr);
      // The double integrator's Jacobians are constant, and its structure is used directly
      // (here and in NewtonDirection); other models' are taken at the iterate.
      double beta = 0.0;
      const bool structured = model_->IsDoubleIntegrator(h, &beta);
      if (!structured) {
        for (int k = 0; k < steps_; ++k) {
          model_->Jacobians({p_[k], v_[k]}, (*u)[k], h, &a_[k], &b_[k]);
        }
      }
      // Gradient by the adjoint sweep: lambda_K = c_K dl/dx_K, lambda_k = c_k dl/dx_k + A^T lambda_{k+1}.
      // The double integrator's in 3-vectors: A^T lambda = (lambda_r, h lambda_r + lambda_v),
      // B^T lambda = beta lambda_r + h lambda_v. The general products' other terms are exact
      // zeros and every sum keeps at most two non-zero terms, so for finite values the results
      // are theirs to the bit (on builds that do not contract a * b + c into an FMA, as the
      // default x86-64 flags do not).
      if (structured) {
        double c = h * DiscountWeight(g, steps_);
        Vec3 lr = c * lp_[steps_], lv = c * lv_[steps_];
        for (int k = steps_ - 1; k >= 0; --k) {
          c = h * DiscountWeight(g, k);
          g_[k] = c * (*u)[k] + (beta * lr + h * lv);
          if (k == 0) break;
          const Vec3 av = h * lr + lv;
          lr = c * lp_[k] + lr;
          lv = c * lv_[k] + av;
        }
      } else {
        Vec6 lam;
        double c = h * DiscountWeight(g, steps_);
        lam.head<3>() = c * lp_[steps_];
        lam.tail<3>() = c * lv_[steps_];
        for (int k = steps_ - 1; k >= 0; --k) {
          c = h * DiscountWeight(g, k);
          g_[k] = c * (*u)[k] + b_[k].transpose() * lam;
          if (k == 0) break;
          Vec6 l;
          l.head<3>() = c * lp_[k];
          l.tail<3>() = c * lv_[k];
          lam = l + a_[k].transpose() * lam;
        }
      }
      for (int k = 0; k < steps_; ++k) {
        const Vec3& uk = (*u)[k];
        active_[k] = std::isfinite(u_max_) && uk.norm() >= u_max_ * (1.0 - 1e-9) &&
                     g_[k].dot(uk) < 0.0;
      }
      ++r.iterations;
      const double tol = std::max(options.tolerance, 1e-14 * std::abs(j));
      bool stepped = false, small = false, final_step = false;
      // The decrease the symmetric Newton models (exact, Gauss-Newton) predicted, and, when
      // neither gave one, the coupled model's or the gradient step's -slope / 2.
      double predicted = 0.0, predicted_other = 0.0;
      double j_next = j;
      // Directions in order: the coupled step (a towards-target v0 re-frozen), exact Newton,
      // Gauss-Newton, projected gradient; the first that lowers J_i (v0 frozen) is taken.
      const int first = refreeze ? 0 : options.exact_hessian ? 1 : 2;
      for (int attempt = first; attempt < 4 && !stepped && !small; ++attempt) {
        if (attempt == 1 && !options.exact_hessian) continue;
        double slope = 0.0;
        if (attempt < 3) {
          if (attempt == 2) GaussNewtonHessians();
          if (!NewtonDirection(attempt < 2, attempt == 0)) continue;
          Vec6 dx = Vec6::Zero();
          for (int k = 0; k < steps_; ++k) {
            du_[k] = ff_[k] + gain_[k] * dx;
            if (structured) {  // A dx + B du = (dx_r + h dx_v + beta du, dx_v + h du)
              const Vec3 dr = dx.head<3>() + h * dx.tail<3>();
              dx.head<3>() = dr + beta * du_[k];
              dx.tail<3>() = dx.tail<3>() + h * du_[k];
            } else {
              dx = a_[k] * dx + b_[k] * du_[k];
            }
            slope += g_[k].dot(du_[k]);
          }
          if (!(slope < 0.0)) continue;  // not a descent direction (indefinite model)
          if (attempt == 0) {
            predicted_other = std::max(predicted_other, -0.5 * slope);
          } else {
            predicted = std::max(predicted, -0.5 * slope);
          }
          if (it == 0 && attempt == 1 && -0.5 * slope < options.estimate_tolerance) {
            r.estimated = true;
            r.decrease = -0.5 * slope;
            small = true;
            break;
          }
          // The Newton decrement: the decrease the model predicts (for a symmetric model).
          if (-0.5 * slope < tol) {
            small = true;
            break;
          }
        } else {
          for (int k = 0; k < steps_; ++k) {
            du_[k] = -g_[k] / (h * DiscountWeight(g, k));
            if (active_[k]) {
              const Vec3 n = (*u)[k].normalized();
              du_[k] -= du_[k].dot(n) * n;
            }
            slope += g_[k].dot(du_[k]);
          }
          if (-slope < tol) {
            small = true;
            break;
          }
          predicted_other = std::max(predicted_other, -0.5 * slope);
        }
        double step = 1.0;
        for (int ls = 0; ls < kLineSearchSteps; ++ls, step *= 0.5) {
          double lin = 0.0;
          for (int k = 0; k < steps_; ++k) {
            u_trial_[k] = ClampNorm((*u)[k] + step * du_[k], u_max_);
            lin += g_[k].dot(u_trial_[k] - (*u)[k]);
          }
          Rollout(x0, u_trial_, &p_trial_, &v_trial_);
          const double jt =
              CostOf(u_trial_, p_trial_, v_trial_, &vd_, desired, &exps_trial_, &exps_trial_layout_);
          if (std::isfinite(jt) && jt < j && jt <= j + kArmijo * std::min(lin, 0.0)) {
            std::swap(*u, u_trial_);
            std::swap(p_, p_trial_);
            std::swap(v_, v_trial_);
            std::swap(exps_, exps_trial_);
            std::swap(exps_layout_, exps_trial_layout_);
            j_next = jt;
            if (trace) trace->push_back(jt);
            stepped = true;
            // Only the exact Newton step converges quadratically.
            final_step = ls == 0 && attempt == 1 && -0.5 * slope < options.final_step_tolerance;
            break;
          }
        }
      }
      // Converged: the decrement is below the tolerance. Stalled: no direction lowers J_i any
      // more though a model predicted a decrease above it (J_i is not smooth there: the kink a
      // pair term has at the cutoff, with a stiff beta0; docs/method-notes.md item 8): the solve
      // ends, not converged, and the predicted decrease stays as what may be left of the gap.
      j = j_next;
      if (!small && !stepped && !final_step) {
        r.stalled = true;
        // The prediction, within what any plan can gain: J_i >= 0 (every term is), and with the
        // bound, a model without negative curvature gains at most the first-order change over
        // the feasible set, sum_k |g_k| 2 u_max. Unbounded, a model's step may leave that set:
        // a bound of 1e-20 was reported as a gap of 2, a tiny d1 as 1e13 (J_i about 2).
        double cap = j;
        if (std::isfinite(u_max_)) {
          double first_order = 0.0;
          for (int k = 0; k < steps_; ++k) first_order += g_[k].norm();
          cap = std::min(cap, 2.0 * u_max_ * first_order);
        }
        r.stalled_decrement = std::min(predicted > 0.0 ? predicted : predicted_other, cap);
        break;
      }
      if (small || final_step) {
        r.converged = true;
        break;
      }
    }
    r.cost_end = refreeze ? CostOf(*u, p_, v_, &vd0_, desired, nullptr, nullptr) : j;
    if (!r.estimated) r.decrease = std::max(0.0, r.cost_start - r.cost_end);
    if (refreeze) {
      // The same decrease with v0_i frozen at the end's positions (the start's may hide a move).
      for (int k = 1; k <= steps_; ++k) vd_[k] = desired.At(p_[k], g.v0_mps, g.arrival_radius_m);
      const double end = CostOf(*u, p_, v_, &vd_, desired, nullptr, nullptr);
      Rollout(x0, u_start_, &p_trial_, &v_trial_);
      const double start = CostOf(u_start_, p_trial_, v_trial_, &vd_, desired, nullptr, nullptr);
      if (std::isfinite(start) && std::isfinite(end)) r.decrease = std::max(r.decrease, start - end);
    }
  }
  u_ = nullptr;
  ForgetOpponents();
  if (traj) {
    traj->Resize(steps_);
    traj->p_world = p_;
    traj->v_world = v_;
    traj->a_world = *u;
  }
  return r;
}

}  // namespace dronegame
