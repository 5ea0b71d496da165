#pragma once
// The one interface every backend implements (solvers/<name>/). The core library knows only
// this interface; backends depend on the core, never the other way round.
//
// A backend is set up once for a robot and a row capacity (`prepare`, may allocate), then
// `solve` is called every cycle (must not throw; the closed-form and native backends must not
// allocate). The cycle re-checks every answer against the rows (see cycle.hpp).

#include <string_view>

#include "pathsafe/certified_exact.hpp"
#include "pathsafe/constraints.hpp"
#include "pathsafe/formulation.hpp"
#include "pathsafe/kinematics.hpp"
#include "pathsafe/robot.hpp"
#include "pathsafe/status.hpp"
#include "pathsafe/task.hpp"
#include "pathsafe/tolerances.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe {

/// Whether formulation f under `rule` can be one-variable on a line q̇(δ) = δ u + w, so that the
/// cycle can give its rows as Problem::line_rows: eq14 always; eq12, and eq11, with linear
/// (`nearest`) rows when J is square and regular (eq. 12's line; eq. 11 adds its speed rows).
constexpr bool rows_on_a_line(Formulation f, CapsuleRule rule) noexcept {
  return f == Formulation::Eq14 ||
         ((f == Formulation::Eq12 || f == Formulation::Eq11) && rule == CapsuleRule::Nearest);
}

/// Everything a backend may read for one cycle; all references stay valid during `solve`.
struct Problem {
  Formulation formulation = Formulation::Eq14;
  CapsuleRule capsule_rule = CapsuleRule::Nearest;
  const Robot* robot = nullptr;
  const Kinematics* kin = nullptr;
  const BrakingTimes* braking_times = nullptr;
  const ConstraintSet* rows = nullptr;
  ObstacleView obstacles;                ///< as each link sees them (grown by human motion and by its radius); for `exact`
  /// exact: every link–obstacle pair's geometry (min_clearance's `each`, link-major) when the
  /// caller computed it (the cycle does, once); nullptr: a backend computes what it needs.
  const LinkObstacleGeometry* pair_geometry = nullptr;
  // eq14 / exact
  const JointVector* qdot_nom = nullptr;      ///< q̇_nom [rad/s]
  const PointVelocities* v_nom = nullptr;     ///< J_P q̇_nom at every chain point [m/s]
  /// eq14, eq12, eq11: the rows on the formulation's line q̇(δ) = δ u + w when the caller
  /// evaluated them (the cycle does, once, for the solve and its re-check; constraints.hpp); no
  /// data: evaluate `rows`. For eq12 and eq11 with them, `line_u` and `line_w` (u = J⁻¹ x',
  /// w = J⁻¹ K ε, J square and regular).
  EvaluatedRows line_rows;
  const JointVector* line_u = nullptr;
  const JointVector* line_w = nullptr;
  /// eq11 under `nearest` without its line (J singular or not square): the rows as pairs when
  /// the caller did not store them (the cycle, when the backend's reads_rows is false); no data:
  /// `rows`.
  PaperPairs paper_pairs;
  // eq11 / eq12
  const TaskJacobian* J = nullptr;            ///< task Jacobian (6×n or 3×n)
  const TaskVector* xdot = nullptr;           ///< x'
  const TaskVector* feedback = nullptr;       ///< K ε
  CertifiedExactOptions exact;                ///< tolerance and budget of a certified `exact`
  /// The caller re-checks every row at the answer's q̇ against tolerance() (SafetyCycle does):
  /// a backend may then skip its own check of the rows (not of its other conditions).
  bool rows_rechecked = false;
};

/// What a certified `exact` answer proves (conventions.md, Certified exact): δ ≤ δ* ≤ upper.
struct Certificate {
  bool present = false;       ///< the backend certified its `exact` answer
  double upper = 1.0;         ///< upper bound on the exact δ*
  double gap = 0.0;           ///< (upper − δ) / upper
  int evaluations = 0;        ///< bound evaluations spent
  bool budget_spent = false;  ///< ended by the work budget, not by the tolerance
};

struct Solution {
  Status status = Status::Failed;
  double delta = 0.0;
  JointVector qdot;          ///< the joint velocity the answer commands [rad/s]
  int binding_row = -1;      ///< the row that limits δ, −1 if none (δ = 1) or unknown
  const char* reason = "";   ///< static string; non-empty when the status is not optimal
  Certificate certificate;   ///< set by a certified `exact` solve

  /// A stop (conventions.md, Fail-safe): δ = 0, q̇ = 0 (`dof` entries), the status and its static reason.
  void stop(int dof, Status why, const char* text) noexcept {
    status = why;
    delta = 0.0;
    qdot.setZero(dof);
    reason = text;
  }
};

class Solver {
 public:
  virtual ~Solver() = default;
  /// Stable name used on the command line (`closed-form`, `glpk-simplex`, …).
  virtual std::string_view name() const noexcept = 0;
  /// Whether the backend can represent this formulation under this capsule rule.
  virtual bool supports(Formulation f, CapsuleRule rule) const noexcept = 0;
  /// Whether norm rows (`sound` capsules) of formulation f are solved as they are rather than
  /// through a bound such as ‖v‖₂ ≤ ‖v‖₁ (exact_rows.hpp needs it to relax them safely).
  virtual bool exact_norm_rows(Formulation f) const noexcept {
    (void)f;
    return false;
  }
  /// Whether solve() of formulation f under `rule` always reads Problem::rows. When it does not,
  /// it solves from line_rows whenever the problem has them, and from paper_pairs (eq11), and the
  /// cycle then evaluates the rows without storing them; eq12 without its line (J singular or
  /// not square) still has its rows.
  virtual bool reads_rows(Formulation f, CapsuleRule rule) const noexcept {
    (void)f;
    (void)rule;
    return true;
  }
  /// Largest row violation [m²] an answer of this backend may show and still be accepted.
  virtual double tolerance() const noexcept { return kRowCheckTolerance; }
  /// Set-up for a robot and a row capacity; may allocate. Called before the first solve.
  virtual void prepare(const Robot& robot, int max_rows) { (void)robot; (void)max_rows; }
  /// Solves one cycle. Never throws.
  virtual void solve(const Problem& problem, Solution& out) noexcept = 0;
};

}  // namespace pathsafe
