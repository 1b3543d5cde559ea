// Energy conservation with eps = eps_w = 1 in the containers beyond the square box of
// test_both_engines.cpp: a 3D box whose depth differs from its width, a vertical cylinder,
// and the 1D column; both engines, one typed test, per-engine tolerances
// (tests/support/engines.hpp). With gravity and a resting plate E = sum (m v^2/2 + m g z)
// plus the springs of open contacts (MD) is a constant of the motion: the side walls, the
// curved wall (the tangent-plane force K delta n derives from the potential K delta^2/2 of
// the distance to the axis) and the plate are all conservative.
#include "support/build.hpp"
#include "support/engines.hpp"

#include <gtest/gtest.h>

namespace vibrobed {
namespace {

using test::EngineTraits;

struct MdFamily {
    template <int Dim> using Engine = MdEngine<Dim>;
};
struct EdFamily {
    template <int Dim> using Engine = EdEngine<Dim>;
};

template <class F> class EnginesConserveEnergy : public ::testing::Test {};
using BothEngines = ::testing::Types<MdFamily, EdFamily>;
TYPED_TEST_SUITE(EnginesConserveEnergy, BothEngines);

constexpr double kD0 = 1e-3;
constexpr double kTc = 5e-5; // t_c [s]

/// Elastic beads on a resting plate under gravity, placed at random with random velocities
/// (RMS 0.3 m/s).
Scenario elastic_bed(int dim, std::size_t n) {
    Scenario s;
    s.dim = dim;
    s.particles.count = n;
    s.particles.diameter = kD0;
    s.particles.initial = InitialPlacement::random;
    s.particles.random_height_factor = 3.0;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 0.3;
    s.contact = ContactSpec::linear(1.0, 1.0, kTc);
    return s;
}

/// Samples of the energy, 2.5 t_c apart (a whole number of MD steps of t_c/200): 2000, or
/// 800 under the sanitizers (the 3D MD beds then take 8 s instead of 20 s); the collision
/// counts asked of a run scale with them.
constexpr int kSamples = test::kSanitizedBuild ? 800 : 2000;
constexpr std::uint64_t scaled(std::uint64_t count_in_2000_samples) {
    return count_in_2000_samples * kSamples / 2000;
}

/// Runs the bed for kSamples samples and checks the worst relative energy drift; returns
/// the engine's final stats and snapshot.
template <class F, int Dim> std::pair<EngineStats, Snapshot<Dim>> check_energy(const Scenario& s) {
    using T = EngineTraits<typename F::template Engine<Dim>>;
    auto e = T::make(s, build_initial_state<Dim>(s), T::energy_steps_per_contact);
    const double e0 = test::total_energy(e.snapshot(), s.gravity);
    double worst = 0.0;
    for (int k = 1; k <= kSamples; ++k) {
        e.advance_to(k * 2.5 * kTc);
        worst = std::max(worst, std::abs(test::total_energy(e.snapshot(), s.gravity) - e0) / e0);
    }
    EXPECT_LT(worst, T::energy_tolerance) << T::name;
    return {e.stats(), e.snapshot()};
}

TYPED_TEST(EnginesConserveEnergy, In3DBoxOfDifferentWidthAndDepth) {
    Scenario s = elastic_bed(3, 40);
    s.box.width = 5 * kD0;
    s.box.depth = 4 * kD0;
    const auto [stats, snap] = check_energy<TypeParam, 3>(s);
    EXPECT_GT(stats.collisions.total(), scaled(2000));   // walls, plate and pairs all took part
    for (std::size_t i = 0; i < snap.size(); ++i) // inside W x D (to the largest overlap)
        EXPECT_LT(snap.position[i][1] + 0.5 * snap.diameter[i], s.box.depth + 0.05 * kD0);
}

TYPED_TEST(EnginesConserveEnergy, In3DCylinder) {
    Scenario s = elastic_bed(3, 40);
    s.box.shape = BoxShape::cylinder;
    s.box.radius = 2.5 * kD0;
    const auto [stats, snap] = check_energy<TypeParam, 3>(s);
    EXPECT_GT(stats.collisions.wall, scaled(300)); // the curved wall took part
    EXPECT_GT(stats.collisions.pair, scaled(300));
    for (std::size_t i = 0; i < snap.size(); ++i) {
        const double rho =
            std::hypot(snap.position[i][0] - s.box.axis(), snap.position[i][1] - s.box.axis());
        EXPECT_LT(rho + 0.5 * snap.diameter[i], s.box.radius + 0.05 * kD0);
    }
}

TYPED_TEST(EnginesConserveEnergy, In1DColumn) {
    const auto [stats, snap] = check_energy<TypeParam, 1>(elastic_bed(1, 8));
    EXPECT_GT(stats.collisions.total(), scaled(100));
}

} // namespace
} // namespace vibrobed
