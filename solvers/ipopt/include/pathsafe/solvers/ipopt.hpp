#pragma once
// `ipopt`: every formulation through COIN-OR Ipopt (interior point, EPL-2.0), as TNLPs built
// from data this backend owns. No Ipopt type appears here (pimpl), so a consumer of this
// header needs neither Ipopt's headers nor its include path.
//   eq14, eq12, eq11: one TNLP over the DenseProgram (dense_program.hpp), min −δ + (μ/2)‖q̇‖²
//     (the μ term keeps q̇ directions no row sees bounded); eq11's equality reduced to
//     independent rows first (Ipopt refuses more equalities than variables); one-variable
//     answers polished onto the active row.
//   exact: per link × obstacle pair, a TNLP over (s, u) from the best points of a grid.
// An answer is Optimal only when it passes this backend's re-check (inside tolerance() [m²]).
// Ipopt allocates in every solve; every solve starts from the same point, so an answer
// depends only on its problem. Details: docs/solvers.md.

#include <memory>

#include "pathsafe/solver.hpp"

namespace pathsafe {

class IpoptSolver final : public Solver {
 public:
  /// Per-solve counters of the last solve (for tests and benchmarks).
  struct Stats {
    int ipopt_calls = 0;      ///< Ipopt solves (exact: one per start of every pair)
    int reused = 0;           ///< of which reran an already built algorithm (ReOptimizeTNLP)
    int iterations = 0;       ///< Ipopt iterations summed over those calls
    int last_return = 0;      ///< Ipopt's ApplicationReturnStatus of the last call
    double max_row_excess = 0.0;  ///< LPs: largest true-row excess of the answer [m²]
  };

  struct Options {
    /// Rerun Ipopt's built algorithm (ReOptimizeTNLP) when the structure is unchanged; off
    /// builds it anew on every call (the answers are the same; tests compare the two).
    bool reuse_algorithm = true;
  };

  IpoptSolver();
  explicit IpoptSolver(Options options);
  ~IpoptSolver() override;
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  std::string_view name() const noexcept override { return "ipopt"; }
  bool supports(Formulation f, CapsuleRule rule) const noexcept override;
  bool exact_norm_rows(Formulation) const noexcept override { return true; }
  double tolerance() const noexcept override;
  /// Creates and initialises the IpoptApplication and reserves the program for `max_rows`.
  void prepare(const Robot& robot, int max_rows) override;
  void solve(const Problem& problem, Solution& out) noexcept override;

  const Stats& last_stats() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pathsafe
