#pragma once
// 64-bit FNV-1a hash, for run ids and the identity of input files.
#include <cstdint>
#include <string_view>

namespace vibrobed {

/// 64-bit FNV-1a hash of bytes (offset basis 0xcbf29ce484222325, prime 0x100000001b3;
/// Fowler, Noll & Vo, http://www.isthe.com/chongo/tech/comp/fnv/). Pass the previous result
/// as h to hash a stream piece by piece.
[[nodiscard]] constexpr std::uint64_t fnv1a64(std::string_view bytes,
                                              std::uint64_t h = 0xcbf29ce484222325ULL) {
    for (const char c : bytes) {
        h ^= static_cast<std::uint8_t>(c);
        h *= 0x100000001b3ULL;
    }
    return h;
}

} // namespace vibrobed
