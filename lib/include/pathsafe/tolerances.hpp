#pragma once
// Named tolerances, each with its reason (SPEC §2).

namespace pathsafe {

/// |a_k| at or below this counts as 0 in a one-variable LP row a_k δ ≤ b_k. Rows are in m²,
/// so this is far below any physically meaningful motion toward an obstacle.
inline constexpr double kZeroRowCoefficient = 1e-12;

/// A one-variable row a δ ≤ b violated by at most this [m²] at the δ returned holds: at
/// contact f = 0 and a feedback term of rounding size (K ε ~ 1e-15) would otherwise make
/// the row infeasible where every LP solver, with its own feasibility tolerance, says δ = 0.
/// Far below kRowCheckTolerance, so such an answer always passes the re-check.
inline constexpr double kRowSlack = 1e-12;

/// A motion term D = t_b [(c − r)ᵀ v + ρ ‖v‖] of the exact criterion within this many
/// ε t_b ‖v‖ (1 m + ‖c‖ + ‖r‖) of 0 is rounding, not motion toward the obstacle: the rounding of
/// c − r. Used by solve_exact and by the NLopt backend's exact solver alike.
inline constexpr double kMotionRoundoff = 16.0;

/// J counts as singular when its smallest singular value is below this.
inline constexpr double kSingularValueMin = 1e-6;

/// An entry of eq11's J or of a point Jacobian within this fraction of the size of the terms it
/// was computed from is rounding (about 450 ε: room for a 48-joint chain's products), stored as
/// 0; the same fraction bounds the error of evaluating an eq11 row (DenseProgram::verifiable).
inline constexpr double kCoefficientRoundoff = 1e-13;

/// A link point slower than this [m/s] imposes nothing (its norm term is not formed).
inline constexpr double kMinPointSpeed = 1e-12;

/// Largest violation of a row [m²] that an answer may show and still pass the re-check
/// (closed form and native solvers; iterative backends state their own).
inline constexpr double kRowCheckTolerance = 1e-9;

}  // namespace pathsafe
