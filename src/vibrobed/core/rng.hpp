#pragma once
// Deterministic random numbers: one seed per scenario, one independent stream
// per purpose. The generator is xoshiro256** seeded through splitmix64 from (seed, stream);
// uniforms and normals are built from raw bits here so results do not depend on the
// standard library's distributions.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace vibrobed {

/// Purposes that draw random numbers; each has its own stream.
enum class RngStream : std::uint64_t {
    diameters = 1,
    initial_positions = 2,
    initial_velocities = 3,
    initial_spins = 4,
};

class Rng {
  public:
    Rng(std::uint64_t seed, RngStream stream) {
        std::uint64_t x = seed ^ (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(stream));
        for (auto& w : s_) w = splitmix64(x);
    }

    /// Next 64 raw bits.
    std::uint64_t next() {
        const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
        const std::uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return result;
    }
    /// Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    /// Uniform in [a, b).
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    /// Standard normal (Box-Muller, both values used in turn).
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        double u1 = 0.0;
        while (u1 <= 0.0) u1 = uniform();
        const double u2 = uniform();
        const double r = std::sqrt(-2.0 * std::log(u1));
        spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
        has_spare_ = true;
        return r * std::cos(2.0 * std::numbers::pi * u2);
    }

    /// The generator's whole state, for checkpoints (io/checkpoint.hpp): a stream drawn
    /// from while a run evolves belongs in the engine's State and its field list. (Today
    /// every stream is drawn from before the run starts, for the initial state, which the
    /// checkpoint stores itself.)
    template <class Self, class F> static void fields(Self& r, F&& f) {
        f("s", r.s_);
        f("spare", r.spare_);
        f("has_spare", r.has_spare_);
    }

  private:
    static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    static std::uint64_t splitmix64(std::uint64_t& x) {
        std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }
    std::uint64_t s_[4]{};
    double spare_ = 0.0;
    bool has_spare_ = false;
};

} // namespace vibrobed
