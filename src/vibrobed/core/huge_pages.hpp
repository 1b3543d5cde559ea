#pragma once
// Transparent huge pages for large arrays: a hint to the kernel, never a change of results.
//
// A random access into an array of hundreds of megabytes (the ED engine's beads, events and
// queue at N = 10^6, where consecutive events are far apart in space) misses the TLB as well
// as the caches when the array is mapped in 4 KiB pages; 2 MiB pages cut the page-table
// walks. Linux maps anonymous memory in huge pages only where asked to when
// /sys/kernel/mm/transparent_hugepage/enabled is "madvise" (a common setting), so the
// arrays are marked MADV_HUGEPAGE and their memory, already written, is collapsed into huge
// pages at once with MADV_COLLAPSE (Linux 6.1 and later; elsewhere the call fails and the
// kernel's background daemon may collapse them later). Errors are ignored: the hint is an
// optimisation, and the memory stays valid either way. Measured in docs/ed.md ("Eighth
// pass").
#include <cstddef>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace vibrobed {

/// Arrays smaller than this [bytes] are left alone: 4 MiB is the least that always holds a
/// whole 2 MiB page wherever it starts (at N = 10^5 the ED engine's arrays gain 1%).
inline constexpr std::size_t kHugePageMinBytes = std::size_t{4} << 20;

/// Asks for the whole 2 MiB pages inside [data, data + bytes) to be huge pages.
inline void advise_huge_pages(const void* data, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
    if (data == nullptr || bytes < kHugePageMinBytes) return;
    const auto a = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t lo = (a + huge - 1) & ~(huge - 1);
    const std::uintptr_t hi = (a + bytes) & ~(huge - 1);
    if (hi <= lo) return;
    void* p = reinterpret_cast<void*>(lo);
    (void)madvise(p, hi - lo, MADV_HUGEPAGE);
#ifndef MADV_COLLAPSE
    constexpr int kCollapse = 25; // the Linux 6.1 value; glibc 2.36's headers lack the name
#else
    constexpr int kCollapse = MADV_COLLAPSE;
#endif
    (void)madvise(p, hi - lo, kCollapse);
#else
    (void)data;
    (void)bytes;
#endif
}

/// The same for a contiguous container (std::vector).
template <class V> void advise_huge_pages(const V& v) noexcept {
    advise_huge_pages(v.data(), v.size() * sizeof(*v.data()));
}

} // namespace vibrobed
