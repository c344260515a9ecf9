// An allocator whose blocks start on a 64-byte cache line, so arrays of 64-byte node rows
// (sparse_grid.h) load and store a row without straddling two lines. Plain new[] (and so
// std::vector) aligns only to 16 bytes.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace mpm {

inline constexpr std::size_t kCacheLine = 64;

template <typename T>
struct CacheAlignedAllocator {
  using value_type = T;
  CacheAlignedAllocator() = default;
  template <typename U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kCacheLine)));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(kCacheLine)); }
  template <typename U>
  bool operator==(const CacheAlignedAllocator<U>&) const { return true; }
};

template <typename T>
using CacheAlignedVector = std::vector<T, CacheAlignedAllocator<T>>;

// Bytes a vector has allocated (its capacity), for memory accounting.
template <typename T, typename A>
std::size_t CapacityBytes(const std::vector<T, A>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace mpm
