#include "pathsafe/sim/joint_path.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/LU>

#include "pathsafe/kinematics.hpp"

namespace pathsafe::sim {

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// Newton refinement of an interpolated q onto the exact pose: the Hermite start is ~1e-10 rad
// off on a 4 ms grid (≲1e-5 rad if a jump of the path acceleration falls inside a step), so
// one or two steps reach round-off; the cap only bounds the cost of a lookup.
constexpr int kMaxRefineSteps = 4;
// ‖r‖_∞ [m, rad] at which a lookup stops refining: a few hundred ulps of a 1 m position.
constexpr double kRefineStop = 1e-13;

// The geometric J at q, and the IK residual r with its Jacobian, from one forward kinematics.
struct PointState {
  Matrix6 J;   // geometric Jacobian [v; ω]
  IkResidual r;
  Matrix6 Jr;  // ∂r/∂q
};

void point_state(const Robot& robot, const JointVector& q, const Pose& target, PointState& s) noexcept {
  Kinematics kin;
  forward_kinematics(robot, q, kin);
  TaskJacobian J;
  task_jacobian(kin, false, J);
  s.J = J;
  IkJacobian Jr;
  ik_residual(kin, target, s.r, &Jr);
  s.Jr = Jr;
}

std::string at_tau(double tau) {
  std::ostringstream os;
  os << std::setprecision(6) << "JointPath: tau = " << tau << " s: ";
  return os.str();
}

}  // namespace

JointPath::JointPath(const Robot& robot, CartesianPath path, const JointVector& q_seed, JointPathOptions options)
    : robot_(robot), path_(std::move(path)), options_(options) {
  const int n = robot_.dof();
  if (n != 6) throw std::invalid_argument("JointPath: the robot must have 6 joints (J square), got " + std::to_string(n));
  if (q_seed.size() != n || !q_seed.allFinite()) throw std::invalid_argument("JointPath: q_seed must hold 6 finite values");
  if (!(options_.grid_step > 0.0) || !std::isfinite(options_.grid_step)) {
    throw std::invalid_argument("JointPath: grid_step must be > 0 [s]");
  }
  if (!(options_.residual_tolerance > 0.0) || !(options_.sigma_min_threshold >= 0.0) ||
      !(options_.max_joint_step > 0.0)) {
    throw std::invalid_argument("JointPath: residual_tolerance and max_joint_step must be > 0, sigma_min_threshold >= 0");
  }

  const double h = options_.grid_step;
  const double T = path_.duration();
  // N intervals of h, the last one ending exactly at T (shorter by less than h); the 1e-9
  // keeps T/h = integer + round-off from adding a sliver interval.
  const int N = std::max(1, static_cast<int>(std::ceil(T / h - 1e-9)));
  tau_.resize(N + 1);
  for (int k = 0; k < N; ++k) tau_[k] = k * h;
  tau_[N] = T;
  q_.assign(N + 1, JointVector::Zero(n));
  qdot_.assign(N + 1, JointVector::Zero(n));
  sigma_min_.assign(N + 1, 0.0);
  iterations_.assign(N + 1, 0);

  InverseKinematics ik(robot_, options_.ik);
  const Matrix3& R_d = path_.rotation();

  JointPathReport& rep = report_;
  rep.samples = N + 1;
  rep.min_sigma_min = std::numeric_limits<double>::infinity();
  rep.q_lowest = JointVector::Constant(n, std::numeric_limits<double>::infinity());
  rep.q_highest = JointVector::Constant(n, -std::numeric_limits<double>::infinity());
  rep.limit_margin = JointVector::Constant(n, std::numeric_limits<double>::infinity());
  long total_iterations = 0;

  const auto t0 = std::chrono::steady_clock::now();
  JointVector q_init = q_seed;
  for (int k = 0; k <= N; ++k) {
    const double tau = tau_[k];
    const PathSample ps = path_.sample(tau);
    const Pose target{ps.position, R_d};
    if (k > 0) q_init = q_[k - 1] + (tau - tau_[k - 1]) * qdot_[k - 1];  // first-order predictor
    const IkResult res = ik.solve(target, q_init, q_[k]);
    if (res.status == IkStatus::Failed) throw std::runtime_error(at_tau(tau) + "inverse kinematics failed");
    if (!(res.error.position < options_.residual_tolerance) || !(res.error.orientation < options_.residual_tolerance)) {
      std::ostringstream os;
      os << at_tau(tau) << "inverse kinematics residual above " << options_.residual_tolerance
         << " (position " << res.error.position << " m, orientation " << res.error.orientation << " rad, "
         << to_string(res.status) << ", target " << ps.position.transpose() << ")";
      throw std::runtime_error(os.str());
    }
    if (!(res.sigma_min >= options_.sigma_min_threshold)) {
      std::ostringstream os;
      os << at_tau(tau) << "too close to a singularity: sigma_min(J) = " << res.sigma_min << " < "
         << options_.sigma_min_threshold;
      throw std::runtime_error(os.str());
    }
    if (k > 0) {
      const double jump = (q_[k] - q_[k - 1]).cwiseAbs().maxCoeff();
      if (jump > options_.max_joint_step) {
        std::ostringstream os;
        os << at_tau(tau) << "joint jump of " << jump << " rad in one grid step (branch switch?)";
        throw std::runtime_error(os.str());
      }
    }
    PointState st;
    point_state(robot_, q_[k], target, st);
    Vector6 xdot;
    xdot << ps.velocity, Vector3::Zero();
    qdot_[k] = st.J.partialPivLu().solve(xdot);
    sigma_min_[k] = res.sigma_min;
    iterations_[k] = res.iterations;

    if (res.sigma_min < rep.min_sigma_min) {
      rep.min_sigma_min = res.sigma_min;
      rep.tau_at_min_sigma_min = tau;
    }
    rep.max_position_error = std::max(rep.max_position_error, res.error.position);
    rep.max_orientation_error = std::max(rep.max_orientation_error, res.error.orientation);
    if (k == 0) {
      rep.first_iterations = res.iterations;
    } else {
      rep.max_iterations = std::max(rep.max_iterations, res.iterations);
      total_iterations += res.iterations;
    }
    for (int i = 0; i < n; ++i) {
      const DhJoint& j = robot_.joints[i];
      rep.q_lowest[i] = std::min(rep.q_lowest[i], q_[k][i]);
      rep.q_highest[i] = std::max(rep.q_highest[i], q_[k][i]);
      if (j.q_min) rep.limit_margin[i] = std::min(rep.limit_margin[i], q_[k][i] - *j.q_min);
      if (j.q_max) rep.limit_margin[i] = std::min(rep.limit_margin[i], *j.q_max - q_[k][i]);
      if (j.qdot_max && *j.qdot_max > 0.0) {
        const double ratio = std::abs(qdot_[k][i]) / *j.qdot_max;
        if (ratio > rep.max_speed_ratio) {
          rep.max_speed_ratio = ratio;
          rep.max_speed_ratio_joint = i;
        }
      }
    }
  }
  rep.ik_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep.mean_iterations = N > 0 ? static_cast<double>(total_iterations) / N : 0.0;
}

int JointPath::lookahead_times(double tau, double horizon, double step, double* out, int capacity) const noexcept {
  int n = 0;
  const double end = std::min(tau + horizon, path_.duration());
  for (double t = tau + step; t < end - 1e-12 && n < capacity - 1; t += step) out[n++] = t;
  if (end > tau && n < capacity) out[n++] = end;
  const std::vector<MoveLSegment>& segs = path_.segments();
  for (size_t k = static_cast<size_t>(path_.segment_at(tau)); k < segs.size() && segs[k].t_start < end; ++k) {
    for (double t : {segs[k].t_start + segs[k].ramp_time, segs[k].t_start + segs[k].ramp_time + segs[k].cruise_time})
      if (t > tau && t < end && n < capacity) out[n++] = t;
  }
  return n;
}

void JointPath::evaluate(double tau, JointVector& q, JointVector& qdot) const noexcept {
  const double T = path_.duration();
  if (!(tau > 0.0)) tau = 0.0;
  if (tau > T) tau = T;
  const int N = static_cast<int>(tau_.size()) - 1;
  int k = static_cast<int>(tau / options_.grid_step);
  k = std::min(std::max(k, 0), N - 1);
  const double span = tau_[k + 1] - tau_[k];
  const double s = span > 0.0 ? std::min(std::max((tau - tau_[k]) / span, 0.0), 1.0) : 0.0;
  // Cubic Hermite on (q_k, q̇_k, q_{k+1}, q̇_{k+1}): q̇ = dq/dτ exactly, so the start of the
  // refinement is O(h⁴) off (O(h²) only in a step holding a jump of the path acceleration).
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0, h10 = s3 - 2.0 * s2 + s;
  const double h01 = -2.0 * s3 + 3.0 * s2, h11 = s3 - s2;
  q = h00 * q_[k] + (h10 * span) * qdot_[k] + h01 * q_[k + 1] + (h11 * span) * qdot_[k + 1];

  PathSample ps;
  path_.sample(tau, ps);
  const Pose target{ps.position, path_.rotation()};
  PointState st;
  for (int step = 0;; ++step) {
    point_state(robot_, q, target, st);
    if (step == kMaxRefineSteps || st.r.lpNorm<Eigen::Infinity>() <= kRefineStop) break;
    const Eigen::PartialPivLU<Matrix6> lu(st.Jr);
    q -= lu.solve(st.r);
  }
  Vector6 xdot;
  xdot << ps.velocity, Vector3::Zero();
  const Eigen::PartialPivLU<Matrix6> lu(st.J);
  qdot = lu.solve(xdot);
}

JointVector JointPath::q(double tau) const noexcept {
  JointVector q, qdot;
  evaluate(tau, q, qdot);
  return q;
}

JointVector JointPath::qdot(double tau) const noexcept {
  JointVector q, qdot;
  evaluate(tau, q, qdot);
  return qdot;
}

void JointPath::write_csv(std::ostream& out) const {
  const int n = robot_.dof();
  out << "tau,x,y,z,vx,vy,vz";
  for (int i = 1; i <= n; ++i) out << ",q" << i;
  for (int i = 1; i <= n; ++i) out << ",qdot" << i;
  out << ",sigma_min,iterations\n";
  const auto precision = out.precision();
  out << std::setprecision(17);
  for (size_t k = 0; k < tau_.size(); ++k) {
    const PathSample ps = path_.sample(tau_[k]);
    out << tau_[k];
    for (int i = 0; i < 3; ++i) out << ',' << ps.position[i];
    for (int i = 0; i < 3; ++i) out << ',' << ps.velocity[i];
    for (int i = 0; i < n; ++i) out << ',' << q_[k][i];
    for (int i = 0; i < n; ++i) out << ',' << qdot_[k][i];
    out << ',' << sigma_min_[k] << ',' << iterations_[k] << '\n';
  }
  out.precision(precision);
}

}  // namespace pathsafe::sim
