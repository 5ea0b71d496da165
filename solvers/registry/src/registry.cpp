#include "pathsafe/solvers/registry.hpp"

#include "pathsafe/config.hpp"
#include "pathsafe/solvers/closed_form.hpp"
#include "pathsafe/solvers/native.hpp"
#if PATHSAFE_HAS_GLPK
#include "pathsafe/solvers/glpk.hpp"
#endif
#if PATHSAFE_HAS_IPOPT
#include "pathsafe/solvers/ipopt.hpp"
#endif
#if PATHSAFE_HAS_NLOPT
#include "pathsafe/solvers/nlopt.hpp"
#endif

namespace pathsafe {

namespace {

template <class T>
std::unique_ptr<Solver> make() {
  return std::make_unique<T>();
}

std::optional<bool> native_warm_started(const Solver& solver) {
  const auto* native = dynamic_cast<const NativeSolver*>(&solver);
  return native ? std::optional<bool>(native->last_stats().warm_started) : std::nullopt;
}

#if PATHSAFE_HAS_GLPK
std::optional<bool> glpk_warm_started(const Solver& solver) {
  const auto* glpk = dynamic_cast<const GlpkSimplexSolver*>(&solver);
  return glpk ? std::optional<bool>(glpk->last_stats().warm_start) : std::nullopt;
}
#endif

}  // namespace

// δ tolerances against glpk-simplex on the same program: the worst |Δδ| that
// tests/crossval_test.cpp measures over its 1000 instances (ipopt 25), where both answers pass
// their checks, in brackets; each tolerance keeps a factor of at least ten:
//   closed-form, native [2e-13]: exact to rounding (a vertex or the 1-D rule).
//   glpk-interior [4e-7, eq14 `sound`]: an interior-point answer read from the dual.
//   ipopt [1e-9 eq11; 2e-8 eq11 `sound` vs the exact 1-D eq12]: eq14/eq12 polished onto the
//     active row, eq11 the interior-point answer.
//   nlopt [2e-13]: eq14/eq12 bisected on the exact rows; eq11 may be pulled back by ≤ 1e-6.
const std::vector<Backend>& backends() {
  using N = NormModel;
  static const std::vector<Backend> list = {
      {"closed-form", &make<ClosedFormSolver>, 1e-9, false, N::Exact, N::Exact, false, nullptr},
#if PATHSAFE_HAS_GLPK
      {"glpk-simplex", &make<GlpkSimplexSolver>, 0.0, false, N::L1, N::L1, false, &glpk_warm_started},
      {"glpk-interior", &make<GlpkInteriorSolver>, 1e-5, false, N::L1, N::L1, false, nullptr},
#endif
#if PATHSAFE_HAS_IPOPT
      {"ipopt", &make<IpoptSolver>, 1e-6, true, N::Exact, N::Exact, false, nullptr},
#endif
#if PATHSAFE_HAS_NLOPT
      {"nlopt", &make<NloptSolver>, 1e-5, false, N::Exact, N::Exact, false, nullptr},
#endif
      {"native", &make<NativeSolver>, 1e-8, false, N::L1, N::Exact, true, &native_warm_started},
  };
  return list;
}

const std::vector<std::string_view>& known_backend_names() {
  static const std::vector<std::string_view> names = {"closed-form", "glpk-simplex", "glpk-interior",
                                                      "ipopt",       "nlopt",        "native"};
  return names;
}

const Backend* find_backend(std::string_view name) noexcept {
  for (const Backend& b : backends())
    if (b.name == name) return &b;
  return nullptr;
}

std::unique_ptr<Solver> make_solver(std::string_view name) {
  const Backend* b = find_backend(name);
  return b ? b->make() : nullptr;
}

std::optional<bool> last_solve_warm_started(const Solver& solver) {
  const Backend* b = find_backend(solver.name());
  if (b == nullptr || b->last_solve_warm_started == nullptr) return std::nullopt;
  return b->last_solve_warm_started(solver);
}

}  // namespace pathsafe
