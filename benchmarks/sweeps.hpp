#pragma once
// How the cycle's cost grows: capsules 1 … 256 on the case study's IRB 140,
// and degrees of freedom 6 (IRB 140), 7 (iiwa) and synthetic chains of 12, 24, 48 joints
// with the 15-capsule operator. Per formulation × solver a series of points, the power law
// c·x^b fitted to the medians (statistics.hpp), and where the series leaves the 4 ms budget:
// the first measured size whose p99 exceeds it, and the size at which the fit reaches it.
// A series stops once a point's median exceeds kAbandonFactor × the budget (larger sizes
// only cost more; the point is reported, the rest is not measured).
// The kernel floor (measure.hpp) is swept beside the solvers as the series "kernel-floor".

#include <optional>
#include <string>
#include <vector>

#include "measure.hpp"
#include "statistics.hpp"
#include "states.hpp"

namespace pathsafe::bench {

/// The controller's cycle budget [µs] (section IV: 4 ms).
inline constexpr double kBudgetUs = 4000.0;
inline constexpr double kAbandonFactor = 10.0;

struct SweepPoint {
  int size = 0;  ///< capsules or joints
  Summary time;  ///< [µs]
  double allocations_per_cycle = 0.0;
  int optimal = 0;
};

struct SweepSeries {
  std::string kind;         ///< "capsules" or "dof"
  std::string formulation;  ///< "eq14", … or "-" for the kernel floor
  std::string solver;       ///< backend name or "kernel-floor"
  std::string task;         ///< "joint", "pose"
  std::vector<SweepPoint> points;
  std::optional<PowerLaw> fit;       ///< on the medians
  std::optional<int> first_over_budget;  ///< first size with p99 > budget
  std::optional<int> first_over_budget_median;  ///< first size with median > budget
  std::optional<double> fitted_size_at_budget;  ///< where the fitted median reaches the budget
  std::optional<int> stopped_after;  ///< the series stopped after this size (over kAbandonFactor × budget)
};

struct SweepPlan {
  std::vector<int> capsules;                ///< sizes of the capsule sweep
  std::vector<Formulation> formulations;    ///< eq12 is swept only where J is square
  std::vector<std::string> solvers;
  Budget budget;
};

/// Capsule sweep on `base` (the case study's states, 15 capsules each): crowds of each size.
std::vector<SweepSeries> capsule_sweep(const StateSequence& base, const SweepPlan& plan);

/// Degree-of-freedom sweep: one sequence per size (15 capsules each), sizes = robot dof.
std::vector<SweepSeries> dof_sweep(const std::vector<const StateSequence*>& sequences, const SweepPlan& plan);

}  // namespace pathsafe::bench
