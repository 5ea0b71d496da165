#include "allocation_counter.hpp"

namespace pathsafe::bench {
namespace {

thread_local allocation::Counts t_begin;  // constant-initialised: never allocates

}  // namespace

void begin_counting() noexcept { t_begin = allocation::this_thread(); }

long end_counting() noexcept {
  return allocation::this_thread().allocations() - t_begin.allocations();
}

}  // namespace pathsafe::bench
