#include "pathsafe/pc/pc_step.hpp"

#include <algorithm>
#include <cmath>

namespace pathsafe::pc {

namespace {

double lookahead_horizon(const ScalingLaw& law, const PathPreview* path, const PcStepOptions& o) noexcept {
  if (path == nullptr || o.stream_joints || law.drives_joints() || !law.is_safety_law()) return 0.0;
  return o.lookahead >= 0.0 ? o.lookahead : o.t_comm + 2.0 / o.message_rate_hz;
}

}  // namespace

PcStep::PcStep(ScalingLaw& law, const PathPreview* path, const PcStepOptions& options, int dof)
    : law_(law),
      path_(path),
      stream_joints_(options.stream_joints),
      lookahead_(lookahead_horizon(law, path, options)),
      // A long horizon keeps its grid within the buffer (the ramp ends take the other half).
      lookahead_step_(std::max(options.lookahead_step, lookahead_ / (kMaxLookahead / 2))),
      hysteresis_(options.resume_distance),
      sender_(options.message_rate_hz),
      q_ahead_(JointVector::Zero(dof)),
      qdot_ahead_(JointVector::Zero(dof)) {
  law_out_.qdot = JointVector::Zero(dof);
  ahead_out_.qdot = JointVector::Zero(dof);
}

// The same law at the path's states the robot may reach while this δ is on its way or in
// force; a failed evaluation is a stop.
double PcStep::lookahead_min(const PcStepInput& in, double delta, PcStepOutput& out) noexcept {
  if (lookahead_ <= 0.0 || !std::isfinite(in.tau)) return delta;
  const double tau = std::min(in.tau, path_->duration());
  const int ahead = path_->lookahead_times(tau, lookahead_, lookahead_step_, ahead_tau_, kMaxLookahead);
  for (int j = 0; j < ahead && delta > 0.0; ++j) {
    path_->evaluate(ahead_tau_[j], q_ahead_, qdot_ahead_);
    law_in_.q = &q_ahead_;
    law_in_.qdot_nom = &qdot_ahead_;
    law_.compute(law_in_, ahead_out_);
    out.compute_us += ahead_out_.compute_us;
    ++out.lookahead_states;
    delta = std::min(delta, ahead_out_.status == Status::Optimal ? ahead_out_.delta : 0.0);
  }
  return delta;
}

void PcStep::update(const PcStepInput& in, PcStepOutput& out) noexcept {
  const bool safety = law_.is_safety_law();
  out.compute_us = 0.0;
  out.lookahead_states = 0;
  if (in.input_status != Status::Optimal) {
    out.status = in.input_status;
    out.reason = "inputs missing or older than allowed";
    out.delta = 0.0;
    out.min_clearance = 0.0;  // unknown: the hysteresis holds until fresh data shows the distance
    out.qdot.setZero(law_out_.qdot.size());
  } else {
    law_in_ = in.state;
    law_.compute(law_in_, law_out_);
    static_cast<LawOutput&>(out) = law_out_;
    out.delta = lookahead_min(in, law_out_.status == Status::Optimal ? law_out_.delta : 0.0, out);
  }
  // The hysteresis acts on what the controller receives: a δ below 1 % (SpeedRefresh 0) is a stop.
  out.offered = stream_joints_ ? out.delta : speed_percent(out.delta) / 100.0;
  out.held = safety ? hysteresis_.apply(out.offered, out.min_clearance) : out.delta;
  out.holding = safety && hysteresis_.holding();
  if (out.held <= 0.0) out.qdot.setZero();
  held_ = out.held;
  out.message = sender_.offer(in.state.t, out.held);
}

}  // namespace pathsafe::pc
