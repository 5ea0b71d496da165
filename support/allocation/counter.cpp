// The replacements behind counter.hpp (see there for why this is an OBJECT library).

#include "allocation/counter.hpp"

#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PATHSAFE_ALLOCATION_SANITIZED 1
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define PATHSAFE_ALLOCATION_SANITIZED 1
#endif
#endif
#if defined(__GLIBC__) && !defined(PATHSAFE_ALLOCATION_SANITIZED) && !defined(PATHSAFE_ALLOCATION_NO_MALLOC_HOOK)
#define PATHSAFE_ALLOCATION_MALLOC_HOOK 1
// glibc exports its allocator under these names too; interposing malloc in the executable and
// forwarding to them is the documented way to wrap it (glibc manual, "Replacing malloc").
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
}
#endif

namespace {

// Constant-initialised and trivially destructible: touching it never allocates, at any point
// of a thread's life.
thread_local pathsafe::allocation::Counts t_counts;

// The allocator underneath operator new, past the malloc hook, so that one `new` counts once.
void* raw_malloc(std::size_t size) noexcept {
#ifdef PATHSAFE_ALLOCATION_MALLOC_HOOK
  return __libc_malloc(size);
#else
  return std::malloc(size);
#endif
}

void raw_free(void* p) noexcept {
#ifdef PATHSAFE_ALLOCATION_MALLOC_HOOK
  __libc_free(p);
#else
  std::free(p);
#endif
}

void* allocate(std::size_t size) {
  ++t_counts.news;
  void* p = raw_malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void* allocate_aligned(std::size_t size, std::align_val_t alignment) {
  ++t_counts.news;
  std::size_t a = static_cast<std::size_t>(alignment);
  if (a < sizeof(void*)) a = sizeof(void*);
  void* p = nullptr;
  if (posix_memalign(&p, a, size == 0 ? 1 : size) != 0) throw std::bad_alloc();
  return p;
}

template <class Allocate>
void* allocate_nothrow(Allocate&& allocate_or_throw) noexcept {
  try {
    return allocate_or_throw();
  } catch (...) {
    return nullptr;
  }
}

void release(void* p) noexcept {
  if (p == nullptr) return;
  ++t_counts.deletes;
  raw_free(p);
}

}  // namespace

namespace pathsafe::allocation {

Counts this_thread() noexcept { return t_counts; }

bool counts_malloc() noexcept {
#ifdef PATHSAFE_ALLOCATION_MALLOC_HOOK
  return true;
#else
  return false;
#endif
}

}  // namespace pathsafe::allocation

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return allocate_nothrow([&] { return allocate(size); });
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return allocate_nothrow([&] { return allocate(size); });
}
void* operator new(std::size_t size, std::align_val_t a) { return allocate_aligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return allocate_aligned(size, a); }
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow([&] { return allocate_aligned(size, a); });
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow([&] { return allocate_aligned(size, a); });
}
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { release(p); }

#ifdef PATHSAFE_ALLOCATION_MALLOC_HOOK
extern "C" {
void* malloc(std::size_t size) noexcept {
  ++t_counts.mallocs;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  ++t_counts.mallocs;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  ++t_counts.mallocs;
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
}
#endif
