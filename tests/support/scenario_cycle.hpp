#pragma once
// A scenario file's state (data/README.md) through SafetyCycle, as `pathsafe eval` runs it: for the
// tests that pin a defect found elsewhere (cross-validation, benchmarks) to a committed file in
// tests/data/regression/, and for the reference test's committed scenarios.

#include <string>

#include "pathsafe/cycle.hpp"
#include "pathsafe/exact_criterion.hpp"
#include "pathsafe/scenario.hpp"

namespace pathsafe::test {

/// tests/data/regression/<name>, loaded (throws InputError as load_scenario does).
Scenario regression_scenario(const std::string& name);

/// lib's solve_exact at the scenario's state (q, q̇_nom, its obstacles and braking times): the
/// reference of the `exact` backends.
ExactDelta solve_exact_at(const Scenario& scenario);

/// One pair on the scenario's state: its t_react, t_comm and task, room for its obstacles.
/// `scenario` and `solver` must outlive it; every update() is one more (warm) cycle.
class ScenarioCycle {
 public:
  ScenarioCycle(const Scenario& scenario, Formulation f, CapsuleRule rule, Solver& solver);
  CycleOutput update();

 private:
  static CycleOptions options(const Scenario& scenario, Formulation f, CapsuleRule rule);
  SafetyCycle cycle_;
  CycleInput in_;
};

}  // namespace pathsafe::test
