#pragma once
/// \file counting_allocator.hpp
/// Replaces the global allocation functions with malloc/free-based ones that count the
/// allocations made by the current thread while `counting_allocator::armed` is set: the
/// no-allocation-per-step tests. Include in exactly ONE source file of a test executable.
///
/// Every replaceable form that pairs with the replaced deletes is defined (plain, array,
/// nothrow), so no pointer from the sanitizer's own operator new ever reaches our free
/// (AddressSanitizer reports such a pair as alloc-dealloc-mismatch). The aligned forms are
/// left to the runtime: they pair only with the aligned deletes.
#include <atomic>
#include <cstdlib>
#include <new>

namespace counting_allocator {
inline thread_local bool armed = false;
inline std::atomic<long> allocations{0};

inline void* allocate(std::size_t size) noexcept {
  if (armed) allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size ? size : 1);
}
}  // namespace counting_allocator

// The replacements forward to malloc/free; GCC cannot see that the pairs match.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (void* p = counting_allocator::allocate(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counting_allocator::allocate(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counting_allocator::allocate(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counting_allocator::allocate(size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#pragma GCC diagnostic pop
