#pragma once
// One status type for every answer the library gives. Every value has a defined
// safe δ: only `Optimal` carries the solver's δ; every other status means a stop (δ = 0).

#include <string_view>

namespace pathsafe {

enum class Status : int {
  Optimal = 0,       ///< solved; δ is the largest safe scaling (may be 0, e.g. at contact)
  Infeasible = 1,    ///< no δ ∈ [0, 1] satisfies the rows (e.g. K ε pushes toward the person)
  Singular = 2,      ///< J is singular or not square where a formulation needs its inverse
  Failed = 3,        ///< the solver failed, hit a limit, or its answer did not pass the check
  InvalidInput = 4,  ///< the input did not validate (never produced inside the cycle)
  StaleInput = 5,    ///< sensor or joint data older than allowed (loop level)
  Unsupported = 6,   ///< the backend cannot represent this formulation or capsule rule
};

/// Stable lower-case name, as printed by the command line (`optimal`, `infeasible`, …).
constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::Optimal: return "optimal";
    case Status::Infeasible: return "infeasible";
    case Status::Singular: return "singular";
    case Status::Failed: return "failed";
    case Status::InvalidInput: return "invalid_input";
    case Status::StaleInput: return "stale_input";
    case Status::Unsupported: return "unsupported";
  }
  return "failed";
}

/// True when the status carries a solution; every other status is a stop.
constexpr bool is_solved(Status s) noexcept { return s == Status::Optimal; }

}  // namespace pathsafe
