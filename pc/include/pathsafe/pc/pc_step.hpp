#pragma once
// One cycle of the external PC of Figs. 4–6: the law at the measured state, the look-ahead
// over the path, the hysteresis of section IV-A and the SpeedRefresh sender. The simulation
// (sim::simulate) and the bridge (bridge::Server) both run their cycle through this class.
//
// Look-ahead (Fig. 5 laws). A δ computed at t joins the next message (≤ 1/rate later), takes
// effect t_comm after that and stays in force one more period: up to H = t_comm + 2/rate.
// Eq. (15) evaluated at the current state only is unsound on the ramps of the path, so the
// law is also evaluated at the path's states (q, q̇_nom)(τ') for τ' ∈ (τ, τ + H] (the person
// as seen now) and the smallest δ is offered. Laws that need the task (eq. 11, eq. 12) get no
// look-ahead: their rows depend on x' at each state. Why this is enough: docs/case-study.md.

#include <limits>

#include "pathsafe/obstacle.hpp"
#include "pathsafe/hysteresis.hpp"
#include "pathsafe/pc/path_preview.hpp"
#include "pathsafe/pc/scaling_law.hpp"
#include "pathsafe/pc/speed_link.hpp"
#include "pathsafe/status.hpp"
#include "pathsafe/task.hpp"
#include "pathsafe/types.hpp"

namespace pathsafe::pc {

struct PcStepOptions {
  double message_rate_hz = 10.0;  ///< SpeedRefresh messages per second (paper: 10 Hz)
  double t_comm = 0.1;            ///< link delay [s] (paper: 100 ms)
  double resume_distance = 0.25;  ///< d_resume of the hysteresis [m]
  double lookahead = -1.0;        ///< H [s]; negative: t_comm + 2/rate; 0: the paper's loop as printed
  double lookahead_step = 0.1;    ///< grid step of the look-ahead [s]
  /// Fig. 4: the PC integrates the law's q̇ and streams q (no SpeedRefresh quantisation, no
  /// look-ahead). Fig. 5 (false): δ goes to the controller as SpeedRefresh.
  bool stream_joints = false;
};

/// What the PC knows at one cycle (pointers valid for the call).
struct PcStepInput {
  LawInput state;  ///< PC time, measured q, programmed q̇_nom, the person as last seen, the task
  double tau = std::numeric_limits<double>::quiet_NaN();  ///< path time [s]; NaN: unknown (no look-ahead)
  /// Not Optimal (e.g. StaleInput): the inputs cannot be trusted; the step is a stop.
  Status input_status = Status::Optimal;
};

/// The law's output at the measured state (status, reason, qdot, min_clearance; delta with
/// the look-ahead, compute_us including it), and what the PC does with it.
struct PcStepOutput : LawOutput {
  double offered = 0.0;       ///< Fig. 5 laws: δ floored to a SpeedRefresh percent
  double held = 0.0;          ///< after the hysteresis: what the PC commands
  bool holding = false;       ///< the hysteresis holds a stop
  int message = -1;           ///< percent of the SpeedRefresh message due now, −1: none
  int lookahead_states = 0;   ///< path states evaluated besides the measured one
};

class PcStep {
 public:
  /// `path` may be null (no look-ahead). The law and the path must outlive the step.
  PcStep(ScalingLaw& law, const PathPreview* path, const PcStepOptions& options, int dof);

  /// Allocates nothing, throws nothing.
  void update(const PcStepInput& in, PcStepOutput& out) noexcept;

  /// The percent a message sent now would carry (a controller that just connected).
  int current_percent() const noexcept { return sender_.current_percent(held_); }
  double lookahead() const noexcept { return lookahead_; }
  const ScalingLaw& law() const noexcept { return law_; }

 private:
  double lookahead_min(const PcStepInput& in, double delta, PcStepOutput& out) noexcept;

  static constexpr int kMaxLookahead = 64;
  ScalingLaw& law_;
  const PathPreview* path_;
  bool stream_joints_;
  double lookahead_;
  double lookahead_step_;
  Hysteresis hysteresis_;
  SpeedSender sender_;
  double held_ = 0.0;
  LawInput law_in_;
  LawOutput law_out_, ahead_out_;
  JointVector q_ahead_, qdot_ahead_;
  double ahead_tau_[kMaxLookahead] = {};
};

}  // namespace pathsafe::pc
