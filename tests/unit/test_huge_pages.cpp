// The huge-page hint for large arrays (core/huge_pages.hpp): it leaves the contents as they
// are, ignores small arrays, and, where the kernel can collapse memory into huge pages
// (MADV_COLLAPSE, Linux 6.1 and later, transparent huge pages not "never"), maps the array's
// whole 2 MiB pages as huge pages at once.
#include "vibrobed/core/huge_pages.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#if defined(__linux__)
#include <cerrno>
#include <sys/mman.h>
#endif

namespace vibrobed {
namespace {

std::vector<std::uint64_t> pattern(std::size_t n) {
    std::vector<std::uint64_t> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = k * 0x9E3779B97F4A7C15ULL;
    return v;
}

TEST(HugePages, ContentsUnchanged) {
    auto big = pattern((std::size_t{16} << 20) / sizeof(std::uint64_t));
    const auto copy = big;
    advise_huge_pages(big);
    EXPECT_EQ(big, copy);
    auto small = pattern(128);
    const auto small_copy = small;
    advise_huge_pages(small);
    EXPECT_EQ(small, small_copy);
    advise_huge_pages(nullptr, std::size_t{64} << 20); // no memory: nothing to do
}

#if defined(__linux__)
/// Kilobytes of huge pages [kB] in the mapping of /proc/self/smaps that contains address a.
long anon_huge_kb(std::uintptr_t a) {
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool inside = false;
    while (std::getline(smaps, line)) {
        std::uintptr_t lo = 0, hi = 0;
        char dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
            inside = lo <= a && a < hi;
            continue;
        }
        if (inside && line.rfind("AnonHugePages:", 0) == 0) return std::stol(line.substr(14));
    }
    return -1;
}

/// Whether this kernel collapses memory into huge pages on request.
bool kernel_collapses() {
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string m;
    if (!std::getline(mode, m) || m.find("[never]") != std::string::npos) return false;
    const std::size_t huge = std::size_t{2} << 20;
    void* p = mmap(nullptr, 2 * huge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) return false;
    const auto a = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) & ~(huge - 1);
    static_cast<char*>(p)[a - reinterpret_cast<std::uintptr_t>(p)] = 1;
    const int r = madvise(reinterpret_cast<void*>(a), huge, 25 /* MADV_COLLAPSE */);
    munmap(p, 2 * huge);
    return r == 0;
}

TEST(HugePages, LargeArrayIsCollapsed) {
    if (!kernel_collapses()) GTEST_SKIP() << "this kernel does not collapse memory on request";
    auto big = pattern((std::size_t{16} << 20) / sizeof(std::uint64_t));
    const auto a = reinterpret_cast<std::uintptr_t>(big.data());
    advise_huge_pages(big);
    // 16 MiB hold at least seven whole 2 MiB pages, wherever the array starts.
    EXPECT_GE(anon_huge_kb(a + (std::size_t{8} << 20)), 7 * 2048);
    EXPECT_EQ(big, pattern(big.size()));
}
#endif

} // namespace
} // namespace vibrobed
