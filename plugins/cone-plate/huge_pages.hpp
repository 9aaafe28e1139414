// An allocator for the detector's large working buffers (a scan's point grid: tens of MB, kept by
// each thread from scan to scan). A block of 2 MB or more is a mapping of its own, aligned to
// 2 MB and marked for transparent huge pages, so that touching it the first time costs one page
// fault per 2 MB instead of one per 4 kB. On a virtual machine a fault costs 5 to 10 us: a
// thread's first scan spent some 0.1 s in them. Where the kernel gives no huge pages (THP
// "never"), the mapping is ordinary memory; a failed mapping is std::bad_alloc, as from new.
// Under THP's "madvise" defrag a first touch may compact memory: for working buffers, not for
// real-time paths.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>

namespace seamtrack::cone_plate {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t(2) << 20;

  HugePageAllocator() = default;
  template <class U>
  explicit HugePageAllocator(const HugePageAllocator<U>& /*other*/) {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return std::allocator<T>{}.allocate(n);
    const std::size_t size = rounded(bytes);
    // One huge page more than needed, then the unaligned head and the tail given back.
    void* mapped =
        mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED) throw std::bad_alloc();
    const auto start = reinterpret_cast<std::uintptr_t>(mapped);
    const std::uintptr_t aligned = (start + kHugePage - 1) & ~(kHugePage - 1);
    if (aligned > start) munmap(mapped, aligned - start);
    if (const std::uintptr_t end = start + size + kHugePage; end > aligned + size)
      munmap(reinterpret_cast<void*>(aligned + size), end - aligned - size);
    madvise(reinterpret_cast<void*>(aligned), size, MADV_HUGEPAGE);  // a hint: may be refused
    return reinterpret_cast<T*>(aligned);
  }

  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage)
      std::allocator<T>{}.deallocate(p, n);
    else
      munmap(p, rounded(bytes));
  }

  template <class U>
  bool operator==(const HugePageAllocator<U>& /*other*/) const {
    return true;  // stateless: any one frees what another allocated
  }

 private:
  static std::size_t rounded(std::size_t bytes) {
    return (bytes + kHugePage - 1) & ~(kHugePage - 1);
  }
};

}  // namespace seamtrack::cone_plate
