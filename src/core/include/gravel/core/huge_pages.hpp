// core: an allocator that asks Linux for 2 MiB pages (transparent huge pages) for large arrays. The
// contact arrays are read by index all over tens of megabytes each step; with 4 KiB pages most of those
// reads also miss the TLB, which costs the 10^5-sphere pair loop about 4 % (docs/performance.md).
// Debian's default THP mode is "madvise", so an array has to ask; small ones do not bother.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include <sys/mman.h>

namespace gravel {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kPage = std::size_t{2} << 20;

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}  // NOLINT: rebinding, as std::allocator

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kPage) return std::allocator<T>().allocate(n);
    const std::size_t rounded = (bytes + kPage - 1) / kPage * kPage;
    void* p = std::aligned_alloc(kPage, rounded);
    if (p == nullptr) throw std::bad_alloc();
    // Before the first touch, so the pages are huge from their first fault. Only advice: where THP is off,
    // the pages stay small and nothing else changes.
    madvise(p, rounded, MADV_HUGEPAGE);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) {
    if (n * sizeof(T) < kPage) return std::allocator<T>().deallocate(p, n);
    std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

/// A vector whose storage, once it reaches 2 MiB, lies on huge pages.
template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

/// As HugePageAllocator, but a value-initialising construct (what resize(n) calls) leaves a trivial T
/// unwritten: for arrays every element of which is written right after, on all threads. std::vector
/// would otherwise zero them first on one thread (a tree build's 16-byte entries of 10^6 particles: 16
/// MB, and the pages' first faults, all serial).
template <class T>
struct UninitialisedHugePageAllocator : HugePageAllocator<T> {
  UninitialisedHugePageAllocator() = default;
  template <class U>
  UninitialisedHugePageAllocator(const UninitialisedHugePageAllocator<U>&) {}  // NOLINT: rebinding

  template <class U>
  void construct(U* p) noexcept {
    static_assert(std::is_trivially_default_constructible_v<U>);
    ::new (static_cast<void*>(p)) U;  // default-initialised: unwritten
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// A huge-page vector whose resize leaves new elements unwritten (see UninitialisedHugePageAllocator).
template <class T>
using HugeBuffer = std::vector<T, UninitialisedHugePageAllocator<T>>;

}  // namespace gravel
