// Cache-line aligned storage for lbmcore's large arrays, on transparent huge pages where the OS offers them.
#pragma once

#include <cstddef>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace runout::lbm {

/// 64-byte aligned allocator (whole cache lines for streaming stores): population arrays, PSM cell records.
template <class T>
struct CacheAlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheAlignedAllocator() = default;
  template <class U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
#if defined(__linux__)
    // Arrays of several huge pages: 2 MB alignment and MADV_HUGEPAGE (the kernel gives huge pages on request
    // only, `madvise` mode), so that the 18 streams of a step do not walk the page tables every 4 kB.
    if (bytes >= kHugeThreshold) {
      void* p = ::operator new(bytes, kHugeAlign);
      (void)madvise(p, bytes, MADV_HUGEPAGE);  // advice only: the arrays work without it
      return static_cast<T*>(p);
    }
#endif
    return static_cast<T*>(::operator new(bytes, kAlign));
  }
  void deallocate(T* p, std::size_t n) noexcept {
#if defined(__linux__)
    if (n * sizeof(T) >= kHugeThreshold) {
      ::operator delete(p, kHugeAlign);
      return;
    }
#endif
    ::operator delete(p, kAlign);
  }
  static constexpr std::align_val_t kHugeAlign{std::size_t{2} << 20};
  static constexpr std::size_t kHugeThreshold = std::size_t{8} << 20;
  template <class U>
  bool operator==(const CacheAlignedAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const CacheAlignedAllocator<U>&) const noexcept {
    return false;
  }
};
}  // namespace runout::lbm
