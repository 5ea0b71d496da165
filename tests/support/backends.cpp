#include "support/backends.hpp"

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

namespace pathsafe::test {

namespace {

template <class T>
std::unique_ptr<Solver> make() {
  return std::make_unique<T>();
}

}  // namespace

// δ tolerances against glpk-simplex on the same program. Worst |Δδ| seen by
// tests/crossval_test.cpp at the default seed (1000 instances; ipopt 25), where both answers
// pass their checks, in brackets; each tolerance keeps a factor of at least ten:
//   closed-form, native [2e-13]: exact to rounding (a vertex or the 1-D rule).
//   glpk-interior [4e-7, eq14 `sound`]: an interior-point answer read from the dual.
//   ipopt [1e-9 eq11; 2e-8 eq11 `sound` vs the exact 1-D eq12]: eq14/eq12 polished onto the
//     active row, eq11 the interior-point answer.
//   nlopt [2e-13]: eq14/eq12 bisected on the exact rows; eq11 may be pulled back by ≤ 1e-6.
const std::vector<Backend>& backends() {
  static const std::vector<Backend> list = {
#if PATHSAFE_HAS_GLPK
      {"glpk-simplex", &make<GlpkSimplexSolver>, 0.0, false, NormModel::L1, NormModel::L1},
#endif
      {"closed-form", &make<ClosedFormSolver>, 1e-9, false, NormModel::Exact, NormModel::Exact},
      {"native", &make<NativeSolver>, 1e-8, false, NormModel::L1, NormModel::Exact, true},
#if PATHSAFE_HAS_GLPK
      {"glpk-interior", &make<GlpkInteriorSolver>, 1e-5, false, NormModel::L1, NormModel::L1},
#endif
#if PATHSAFE_HAS_IPOPT
      {"ipopt", &make<IpoptSolver>, 1e-6, true, NormModel::Exact, NormModel::Exact},
#endif
#if PATHSAFE_HAS_NLOPT
      {"nlopt", &make<NloptSolver>, 1e-5, false, NormModel::Exact, NormModel::Exact},
#endif
  };
  return list;
}

const Backend* find_backend(std::string_view name) {
  for (const Backend& b : backends())
    if (b.name == name) return &b;
  return nullptr;
}

std::vector<std::string> backend_names() {
  std::vector<std::string> names;
  for (const Backend& b : backends()) names.emplace_back(b.name);
  return names;
}

std::string backend_test_name(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) c = '_';
  return out;
}

}  // namespace pathsafe::test
