#pragma once
// Speed-scaling laws compared in the case study, behind one interface: every law maps what the
// external PC knows at one 4 ms cycle to a δ ∈ [0, 1].
//   nominal   δ = 1 (no safety)
//   zone      protective / warning fields: stop, reduced speed, full speed by distance
//   iso-ssm   ISO/TS 15066 speed and separation monitoring, per robot link and human capsule
//   paper     the paper's formulations (eq. 14 under either capsule rule, eq. 12, eq. 11) through
//             pathsafe::SafetyCycle and any backend
// Laws of Fig. 5 (nominal, zone, iso-ssm, eq14) output δ only; the controller scales its own
// trajectory. Laws of Fig. 4 (eq12, eq11) also command q̇: the PC integrates q itself.

#include <memory>
#include <string>
#include <string_view>

#include "pathsafe/cycle.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/task.hpp"

namespace pathsafe::pc {

/// What the external PC knows at one cycle (all pointers valid for the call).
struct LawInput {
  double t = 0.0;                      ///< [s]
  const JointVector* q = nullptr;      ///< measured joint position [rad]
  const JointVector* qdot_nom = nullptr;  ///< programmed joint velocity at δ = 1 [rad/s]
  const Obstacle* obstacles = nullptr;    ///< the person as the PC last saw it
  int obstacle_count = 0;
  const Task* task = nullptr;          ///< path task at τ (Fig. 4 laws)
  double obstacle_age = 0.0;           ///< t minus the time the person was sensed [s]
  double velocity_lag = 0.0;           ///< age of the velocity estimate at that time [s] (SkeletonVelocity::lag)
};

struct LawOutput {
  Status status = Status::Optimal;
  double delta = 1.0;
  JointVector qdot;                    ///< commanded q̇ (Fig. 4 laws only)
  /// The clearance the hysteresis resumes on [m]: to the person, or to the obstacles as a law
  /// with human motion grows them (CycleOutput::row_clearance).
  double min_clearance = std::numeric_limits<double>::infinity();
  double compute_us = 0.0;             ///< time spent in the law [µs]
  const char* reason = "";             ///< why, when the status is not Optimal
};

class ScalingLaw {
 public:
  virtual ~ScalingLaw() = default;
  virtual std::string name() const = 0;
  /// True for the laws of Fig. 4, whose q̇ the PC integrates (eq. 11, eq. 12).
  virtual bool drives_joints() const noexcept { return false; }
  /// False for a law without a safety function (nominal): no hysteresis, no PC link.
  virtual bool is_safety_law() const noexcept { return true; }
  virtual void compute(const LawInput& in, LawOutput& out) noexcept = 0;
};

/// δ = 1 always.
class NominalLaw final : public ScalingLaw {
 public:
  std::string name() const override { return "nominal"; }
  bool is_safety_law() const noexcept override { return false; }
  void compute(const LawInput& in, LawOutput& out) noexcept override;
  explicit NominalLaw(const Robot& robot) : robot_(robot) {}

 private:
  Robot robot_;
  Kinematics kin_;
};

/// Zone-based speed reduction (safety laser scanner fields, ISO 10218-2 practice): minimum
/// link–person clearance below `protective_m` → stop; below `warning_m` → `reduced_delta`.
struct ZoneParameters {
  double protective_m = 0.40;   ///< protective field [m]
  double warning_m = 1.00;      ///< warning field [m]
  double reduced_delta = 0.30;  ///< reduced speed as a fraction of programmed speed
};
class ZoneLaw final : public ScalingLaw {
 public:
  ZoneLaw(const Robot& robot, ZoneParameters p) : robot_(robot), p_(p) {}
  std::string name() const override { return "zone"; }
  void compute(const LawInput& in, LawOutput& out) noexcept override;

 private:
  Robot robot_;
  ZoneParameters p_;
  Kinematics kin_;
};

/// ISO/TS 15066 speed and separation monitoring, as in CNR-STIIMA's ssm_safety: per robot link
/// and human capsule, with d the clearance,
///   v_max = √(v_h² + a² T_r² + 2 a (d − C)) − a T_r − v_h   (clamped at 0),
/// and δ = min over pairs of v_max / v_toward, v_toward the link's speed toward the capsule at
/// δ = 1 (the largest over the link's ends and its closest point).
struct SsmParameters {
  double human_speed = 1.6;      ///< v_h [m/s], ISO 13855 walking speed
  double deceleration = 1.0;     ///< a [m/s²], the robot's assumed constant braking deceleration
  double reaction_time = 0.2;    ///< T_r [s], sensing + PC + link latency (t_react + t_comm)
  double intrusion = 0.05;       ///< C [m], tracker uncertainty (the body volume is in the capsules)
};
/// The protective separation distance S_p of ISO/TS 15066 (5.5.4) for robot speed v_r toward
/// the human: v_h T_r + v_h v_r / a + v_r T_r + v_r² / (2 a) + C.
double protective_separation(const SsmParameters& p, double v_r) noexcept;
/// The largest v_r with S_p(v_r) ≤ d (the formula above).
double ssm_max_speed(const SsmParameters& p, double d) noexcept;

class SsmLaw final : public ScalingLaw {
 public:
  SsmLaw(const Robot& robot, SsmParameters p) : robot_(robot), p_(p) {}
  std::string name() const override { return "iso-ssm"; }
  void compute(const LawInput& in, LawOutput& out) noexcept override;

 private:
  Robot robot_;
  SsmParameters p_;
  Kinematics kin_;
  PointVelocities v_{};
};

/// The paper's formulations through the library's cycle and any backend.
class PaperLaw final : public ScalingLaw {
 public:
  /// `label` names the law in tables (e.g. "eq14-nearest"). The solver must outlive the law.
  PaperLaw(std::string label, const Robot& robot, const CycleOptions& options, Solver& solver);
  std::string name() const override { return label_; }
  bool drives_joints() const noexcept override { return needs_task(cycle_.options().formulation); }
  void compute(const LawInput& in, LawOutput& out) noexcept override;
  const SafetyCycle& cycle() const noexcept { return cycle_; }

 private:
  std::string label_;
  SafetyCycle cycle_;
  CycleInput input_;
  CycleOutput output_;
};

}  // namespace pathsafe::pc
