#pragma once
// The per-cycle API: an immutable model, a workspace sized once, and
// `update(input, output)`.
//
//   pathsafe::ClosedFormSolver solver;                       // any backend
//   pathsafe::SafetyCycle cycle(robot, options, solver);     // validates, allocates once
//   for (;;) {                                              // every 4 ms
//     input.q = read_joints(); input.qdot_nom = programmed_velocity();  // + obstacles
//     cycle.update(input, output);                          // no allocation, no throw
//     send_speed(output.delta);
//   }
//
// Each cycle: forward kinematics, rows (eqs. 8–9), the formulation's solve, and the
// fail-safe re-check: an answer that violates a row by more than the backend's tolerance,
// or is not finite, becomes a stop (δ = 0, q̇ = 0, status `Failed`).

#include <limits>
#include <memory>
#include <vector>

#include "pathsafe/constraints.hpp"
#include "pathsafe/exact_rows.hpp"
#include "pathsafe/formulation.hpp"
#include "pathsafe/human_motion.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/obstacle.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/solver.hpp"
#include "pathsafe/status.hpp"
#include "pathsafe/task.hpp"

namespace pathsafe {

struct CycleOptions {
  Formulation formulation = Formulation::Eq14;
  CapsuleRule capsule_rule = CapsuleRule::Nearest;
  double t_react = 0.0;    ///< reaction time of the safeguarding system [s]
  double t_comm = 0.0;     ///< communication delay estimate [s]
  int max_obstacles = 64;  ///< workspace capacity; more obstacles in one cycle → InvalidInput
  CertifiedExactOptions exact;  ///< certified `exact`: tolerance in (0, 1), budget 1..kMaxExactEvaluations
  /// eq11, eq12: the paper's rows, or eq. (2) itself through refined pieces (exact_rows.hpp),
  /// within `exact.tolerance`; its budget counts the solves.
  Criterion criterion = Criterion::Rows;
  /// The person's motion while the robot stops (human_motion.hpp); `none` is the paper.
  HumanMotionOptions human_motion;
};

struct CycleInput {
  JointVector q;                     ///< [rad]
  JointVector qdot_nom;              ///< programmed joint velocity at δ = 1 (eq14, exact) [rad/s]
  const Obstacle* obstacles = nullptr;
  int obstacle_count = 0;
  const Task* task = nullptr;        ///< x', desired pose and K (eq11, eq12)
  double obstacle_age = 0.0;         ///< time since the obstacles were sensed [s]; the person moves then too
  double velocity_lag = 0.0;         ///< how much older their velocities are than their positions [s]
};

struct CycleOutput {
  Status status = Status::Failed;
  double delta = 0.0;                ///< δ ∈ [0, 1]; 0 on every status but Optimal
  JointVector qdot;                  ///< commanded joint velocity [rad/s]; 0 on a stop
  int binding_row = -1;              ///< index into rows(); −1 when δ = 1 by its bound
  int binding_link = 0;              ///< link of the binding row (0: none)
  int binding_obstacle = -1;         ///< obstacle of the binding row (−1: none)
  /// From the links (their capsules, Robot::link_radius) to the person as sensed [m]; +inf: no obstacles.
  double min_clearance = std::numeric_limits<double>::infinity();
  /// The clearance to the obstacles as the rows see them (grown with human motion; else
  /// min_clearance): the distance of √(min f), on which the hysteresis resumes [m].
  double row_clearance = std::numeric_limits<double>::infinity();
  double max_row_violation = 0.0;    ///< largest row excess of the solver's answer [m²]
  double cycle_time_us = 0.0;        ///< whole update: kinematics, rows, solve, check [µs]
  const char* reason = "";           ///< non-empty when the status is not Optimal
  Certificate certificate;           ///< the bound of a certified `exact` answer (else not present)
};

class SafetyCycle {
 public:
  /// Validates the robot and options (throws std::invalid_argument with the field named)
  /// and sizes the workspace. The solver must outlive the cycle.
  SafetyCycle(Robot robot, CycleOptions options, Solver& solver);
  SafetyCycle(SafetyCycle&&) noexcept;
  SafetyCycle& operator=(SafetyCycle&&) noexcept;
  ~SafetyCycle();

  /// One cycle. Never throws, never allocates (with an allocation-free backend).
  void update(const CycleInput& input, CycleOutput& output) noexcept;

  const Robot& robot() const noexcept { return robot_; }
  const CycleOptions& options() const noexcept { return options_; }
  const BrakingTimes& braking_times() const noexcept { return braking_times_; }
  const Kinematics& kinematics() const noexcept { return kin_; }
  /// This cycle's rows (eqs. 8–9); empty for `exact`, whose constraint is eq. (2) itself.
  /// When the backend reads only their values (Solver::reads_rows), they are assembled here,
  /// on the first call after an update, from that update's state: const but writing the cycle's
  /// workspace, so call it from the thread that runs update(), as every other member.
  const ConstraintSet& rows() const noexcept;
  const PointVelocities& nominal_point_velocities() const noexcept { return v_nom_; }

 private:
  void stop(CycleOutput& out, Status status, const char* reason) const noexcept;
  double check_answer(const Problem& problem, const Solution& sol, double delta) noexcept;
  ObstacleView obstacles_seen(const CycleInput& in) noexcept;
  bool build_rows(const CycleInput& in, ObstacleView seen) noexcept;
  void set_task_line() noexcept;
  void accept(const Problem& problem, const CycleInput& in, CycleOutput& out) noexcept;

  Robot robot_;
  CycleOptions options_;
  BrakingTimes braking_times_;
  Solver* solver_;
  // Workspace, sized once.
  Kinematics kin_;
  PointVelocities v_nom_{};
  PointVelocities v_check_{};
  mutable ConstraintSet rows_;        ///< assembled in rows() while rows_pending_
  mutable bool rows_pending_ = false;
  bool stores_rows_ = true;           ///< the backend reads rows_ (Solver::reads_rows), or the refinement does
  ObstacleView rows_obstacles_;       ///< what rows() assembles against
  std::vector<Obstacle> obstacles_;   ///< the input's, for rows() when no per-link list is kept
  TaskJacobian J_;
  TaskVector xdot_;
  TaskVector feedback_;
  Solution solution_;
  std::unique_ptr<ExactRefinement> refinement_;  ///< with Criterion::Exact
  std::vector<Obstacle> seen_;                   ///< per link, with human motion or link radii (link-major)
  std::vector<EvaluatedRow> line_rows_;          ///< eq14, eq12, eq11: the rows on the formulation's line
  int line_count_ = 0;                           ///< entries of line_rows_ this cycle
  JointVector u_, w_;                            ///< eq12's line (eq11's too), when its rows are only evaluated
  PointVelocities v_u_{}, v_w_{};
  bool line_regular_ = false;                    ///< eq12, eq11: J was square and regular this cycle
  PairStorage pairs_;                            ///< eq11 without its line: the rows as pairs, when only evaluated
  int pair_count_ = -1;                          ///< pairs_ written this cycle (−1: none)
  std::vector<LinkObstacleGeometry> geometry_;   ///< exact: each pair's, shared by the solve and the re-check
};

/// Validation at the edge: throws std::invalid_argument naming the field.
void validate(const Robot& robot);
void validate(const CycleOptions& options);

}  // namespace pathsafe
