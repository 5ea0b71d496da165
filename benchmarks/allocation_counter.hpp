#pragma once
// Heap allocations counted per cycle: closed-form and native must make none (counted and
// printed, docs/benchmarks.md).
//
// The benchmark's begin / end words over the project's one allocation counter,
// support/allocation/counter.hpp (shared with tests/allocation_test.cpp; linked into
// pathsafe-bench as the OBJECT library pathsafe_allocation_counter). Allocations are operator
// new and, where counts_malloc(), malloc / calloc / realloc, each counted once; frees are not
// counted (a cycle that frees what it allocated still allocated).

#include "allocation/counter.hpp"

namespace pathsafe::bench {

using allocation::counts_malloc;

/// Starts counting this thread's allocations (never allocates itself).
void begin_counting() noexcept;
/// Stops counting; returns the allocations made on this thread since begin_counting().
long end_counting() noexcept;

}  // namespace pathsafe::bench
