#pragma once
// Named tolerances, each with its reason (docs/conventions.md, "Tolerances").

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

/// The rank rule of eq. 11's equality elimination (null_space.hpp): a singular value at most
/// this fraction of the largest is rounding of the matrix's entries, i.e. 0. J and x' are
/// O(1) [m, m/s], and a kept direction this weak is still solved as stated (GLPK, the
/// reference, does the same); only rounding is dropped.
inline constexpr double kRankRelativeTolerance = 1e-10;

/// A direction of J with a singular value below this [m] has no task authority: J counts as
/// singular in eq. 12, and native's eq. 11 moves along such a direction only within
/// kNullMotionTaskBudget instead of following it with joint speeds ~1/σ. J is O(1) m for the
/// arms we model, so such a direction would need joint speeds 1e6 × the task speed.
inline constexpr double kSingularValueMin = 1e-6;

/// Factor by which the certified bound σ_min ≥ 1 / ‖R⁻¹‖_F (6 × 6: ‖A⁻¹‖_F) must clear a rank
/// rule before the SVD is skipped (null_space.hpp): the rounding of R and of its inverse, or of
/// A⁻¹ by elimination (times its pivot growth, ≤ 32), is ~κ ε relative, 1e-10 at κ = 1e6, so
/// 1 % more is a margin far beyond it and costs the SVD only within 1.01 √6 of the threshold.
inline constexpr double kCertifiedRankMargin = 1.01;

/// ‖U_⊥ᵀ(δ x' + K ε)‖ [m/s, rad/s] up to which eq. 11's task equality counts as consistent
/// along the directions J cannot move (U_⊥: the left singular vectors below kSingularValueMin).
/// With kNullMotionTaskBudget it keeps native's task residual within half of
/// kCycleEqualityTolerance (4e-8 + 6 × 1e-9 < 5e-8 on an O(1) target).
inline constexpr double kTaskConsistencyTolerance = 4e-8;

/// Largest task motion σ_i |z_i| [m/s, rad/s] allowed along a right singular vector whose
/// σ_i < kSingularValueMin is treated as null-space motion: such a direction gets no task
/// authority (no 1/σ amplification), and what it moves stays inside the cycle's check.
inline constexpr double kNullMotionTaskBudget = 1e-9;

/// An entry of eq11's J or of a point Jacobian within this fraction of the size of the terms it
/// was computed from is rounding (about 450 ε: room for a 48-joint chain's products), stored as
/// 0; the same fraction bounds the error of evaluating an eq11 row (DenseProgram::verifiable).
inline constexpr double kCoefficientRoundoff = 1e-13;

/// A link point slower than this [m/s] imposes nothing (its norm term is not formed).
inline constexpr double kMinPointSpeed = 1e-12;

/// ‖RᵀR − I‖_F above which a robot's fixed rotation is not a rotation: a URDF's rpy and the
/// axis alignment give orthonormal matrices to ~1e-15; anything past 1e-9 is bad data.
inline constexpr double kRotationTolerance = 1e-9;

/// Largest violation of a row [m²] that an answer may show and still pass the re-check
/// (closed form and native solvers; iterative backends state their own).
inline constexpr double kRowCheckTolerance = 1e-9;

// --- The cycle's acceptance of a backend's answer (SafetyCycle::update). An answer outside
// any of these is a stop (status `failed`), never a δ. A backend checks its own answer inside
// them, so that what it returns as Optimal passes.

/// δ may lie this far outside [0, 1] [1] (rounding of a solver's bound handling) and is then
/// clamped; farther is no answer.
inline constexpr double kCycleDeltaSlack = 1e-9;

/// Task equality after a solve, relative: ‖J q̇ − (δ x' + K ε)‖ ≤ this (1 + ‖δ x' + K ε‖)
/// (eq11, eq12), or ‖q̇ − δ q̇_nom‖ ≤ this (1 + ‖q̇_nom‖) (eq14, exact). Loose enough for an
/// interior point's residual (~1e-8), tight against any real task error at the 4 ms cycle.
inline constexpr double kCycleEqualityTolerance = 1e-7;

/// Margin [m] by which an `exact` answer may enter a ball of eq. (2) and still pass: the
/// iterative backends' own margin plus the rounding of the sampled check.
inline constexpr double kCycleExactMargin = 1e-7;

/// Samples of s per link at which an `exact` answer is re-checked against eq. (2).
inline constexpr int kCycleExactSamples = 64;

}  // namespace pathsafe
