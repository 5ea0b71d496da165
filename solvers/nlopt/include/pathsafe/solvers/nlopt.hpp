#pragma once
// `nlopt`: every formulation through NLopt, as a cross-check of the LP backends. NLopt's
// types stay in the sources (pimpl), so this header needs only pathsafe's own.
//   eq14, eq12, eq11: the DenseProgram (dense_program.hpp) by SLSQP, `sound` norm terms as
//     smoothed cone rows; every answer polished against the exact rows. NLopt cannot prove
//     infeasibility, so a phase 1 with a dual certificate decides it, else Failed (never a guess).
//   exact: per link × obstacle pair, BOBYQA over (s, u) from the best points of a grid.
// tolerance() [m²] leaves room for the cycle's own evaluation of the rows. Warm start from the
// previous answer of the same formulation and size. Allocates per solve. Details:
// docs/solvers.md.

#include <memory>
#include <string_view>

#include "pathsafe/solver.hpp"

namespace pathsafe {

struct NloptOptions {
  bool warm_start = true;      ///< start SLSQP from the previous answer
  int max_evaluations = 1000;  ///< per NLopt run; reaching it → Failed (SLSQP) [evaluations]
};

class NloptSolver final : public Solver {
 public:
  /// Largest row violation an answer may show [m²] (see the header comment).
  static constexpr double kTolerance = 1e-9;

  /// What the last solve did (for tests and benchmarks).
  struct Stats {
    int evaluations = 0;       ///< objective evaluations over every NLopt run
    int runs = 0;              ///< NLopt runs (main, phase 1, restarts, per exact pair)
    bool warm_started = false; ///< SLSQP started from the previous answer
    bool phase1 = false;       ///< a phase 1 was needed
    bool pulled_back = false;  ///< eq11: the answer was pulled back to the feasible set
  };

  explicit NloptSolver(NloptOptions options = {});
  ~NloptSolver() override;
  NloptSolver(NloptSolver&&) noexcept;
  NloptSolver& operator=(NloptSolver&&) noexcept;
  NloptSolver(const NloptSolver&) = delete;
  NloptSolver& operator=(const NloptSolver&) = delete;

  std::string_view name() const noexcept override { return "nlopt"; }
  /// eq14, eq12, eq11 and exact, under both capsule rules.
  bool supports(Formulation f, CapsuleRule rule) const noexcept override;
  bool exact_norm_rows(Formulation) const noexcept override { return true; }
  double tolerance() const noexcept override { return kTolerance; }
  /// Creates the NLopt objects and reserves the dense program (allocates).
  void prepare(const Robot& robot, int max_rows) override;
  void solve(const Problem& problem, Solution& out) noexcept override;

  const Stats& last_stats() const noexcept;
  /// Forgets the previous answer: the next solve starts cold.
  void reset_warm_start() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pathsafe
