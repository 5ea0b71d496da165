#pragma once
// Heap allocations counted over a region of code: the one counter behind the allocation tests
// (tests/allocation_test.cpp) and the benchmarks' allocations per cycle (no heap allocation
// on the per-cycle path).
//
// Why shared, and why an OBJECT library: counting means replacing the global operator new,
// and a replacement belongs to a whole program. counter.cpp is therefore built once as the
// OBJECT library pathsafe_allocation_counter, whose definitions land in each executable that
// links it (pathsafe_tests, pathsafe-bench) and in no library of the project.
//
// counter.cpp replaces every global operator new / delete (plain, array, sized, aligned,
// nothrow) and, on glibc without a sanitizer, interposes malloc / calloc / realloc too, because
// Eigen allocates through std::malloc, not operator new (-DPATHSAFE_ALLOCATION_NO_MALLOC_HOOK
// turns that part off). Every call is counted once, on the thread that made it, in
// thread-local counts that are read and written without allocating.

namespace pathsafe::allocation {

/// Calls made by one thread.
struct Counts {
  long news = 0;     ///< operator new, every form
  long deletes = 0;  ///< operator delete, every form, non-null pointers only
  long mallocs = 0;  ///< malloc / calloc / realloc; always 0 unless counts_malloc()

  /// Heap allocations (frees not counted: a region that frees what it allocated still allocated).
  long allocations() const noexcept { return news + mallocs; }
  /// Every call, frees included: 0 means the region never touched the heap.
  long total() const noexcept { return news + deletes + mallocs; }
};

/// This thread's counts since it started (never allocates).
Counts this_thread() noexcept;

/// True when malloc & co. are counted (glibc, no sanitizer, no opt-out); else operator new only.
bool counts_malloc() noexcept;

/// Counts this thread's calls from construction on; counters may nest.
class ScopedCounter {
 public:
  ScopedCounter() noexcept : start_(this_thread()) {}
  /// The calls made on this thread since construction.
  Counts counts() const noexcept {
    const Counts now = this_thread();
    return {now.news - start_.news, now.deletes - start_.deletes, now.mallocs - start_.mallocs};
  }

 private:
  Counts start_;
};

/// The calls `body()` makes on this thread.
template <class F>
Counts count(F&& body) {
  const ScopedCounter counter;
  body();
  return counter.counts();
}

}  // namespace pathsafe::allocation
