// std::vector with storage on a cache-line (64-byte) boundary, for the arrays the hot
// loops stream through. malloc gives 16 bytes; then where an AVX2 load of 32 bytes splits
// a cache line depends on the heap's history, and the same passes ran 12-17 % slower at a
// 16-byte offset than on a line boundary (N = 1000 and 350; docs/notes/performance.md,
// "Cache-line alignment").
// The Eigen vectors get the same boundary from EIGEN_MAX_ALIGN_BYTES=64 (CMakeLists.txt).
#pragma once
#include <cstddef>
#include <new>
#include <vector>

namespace snnctrl {

constexpr std::size_t kCacheLineBytes = 64;

template <class T>
struct CacheLineAllocator {
  typedef T value_type;
  CacheLineAllocator() noexcept = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kCacheLineBytes}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kCacheLineBytes}); }
};

template <class T, class U>
bool operator==(const CacheLineAllocator<T>&, const CacheLineAllocator<U>&) noexcept {
  return true;
}
template <class T, class U>
bool operator!=(const CacheLineAllocator<T>&, const CacheLineAllocator<U>&) noexcept {
  return false;
}

template <class T>
using AlignedVector = std::vector<T, CacheLineAllocator<T>>;

}  // namespace snnctrl
