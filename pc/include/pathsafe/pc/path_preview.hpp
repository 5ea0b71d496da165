#pragma once
// What the external PC knows of the programmed path: the states (q, q̇_nom)(τ) at δ = 1 for
// any path time τ, so it can check the states the robot may reach before its δ takes effect
// (the look-ahead of pc_step.hpp).

#include "pathsafe/types.hpp"

namespace pathsafe::pc {

class PathPreview {
 public:
  virtual ~PathPreview() = default;

  virtual int dof() const noexcept = 0;
  /// T [s]: the path time at which the motion ends.
  virtual double duration() const noexcept = 0;
  /// True once τ has reached the end (with the path's own round-off allowance).
  virtual bool finished(double tau) const noexcept { return tau >= duration(); }
  /// q(τ), q̇_nom(τ) at δ = 1 [rad, rad/s], τ clamped to [0, T]. No allocation.
  virtual void evaluate(double tau, JointVector& q, JointVector& qdot_nom) const noexcept = 0;
  /// Path times in (τ, min(τ + horizon, T)] at which the law is evaluated: a grid of `step`,
  /// the end of the window, and every time in between where the programmed speed may peak
  /// (so the window's largest speed is among them). Writes at most `capacity`; returns the count.
  virtual int lookahead_times(double tau, double horizon, double step, double* out, int capacity) const noexcept = 0;
};

}  // namespace pathsafe::pc
