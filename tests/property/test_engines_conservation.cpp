// Energy conservation with eps = eps_w = 1 in 3D (box with walls, vertical cylinder) and in
// the 1D column, for both engines: one typed test, per-engine tolerances
// (tests/support/engines.hpp). With gravity and a resting plate E = sum (m v^2/2 + m g z)
// plus the springs of open contacts (MD) is a constant of the motion: the side walls, the
// curved wall (the tangent-plane force K delta n derives from the potential K delta^2/2 of
// the distance to the axis) and the plate are all conservative.
#include "../support/engines.hpp"

#include <gtest/gtest.h>

namespace vibrobed {
namespace {

using support::kD0;
using support::kG;

template <class T> class EnginesConserveEnergy : public ::testing::Test {};
using BothEngines = ::testing::Types<support::Md, support::Ed>;
TYPED_TEST_SUITE(EnginesConserveEnergy, BothEngines);

/// Runs an elastic bed to t_end and returns the worst relative energy drift and the number
/// of collisions.
template <class E, int Dim>
std::pair<double, std::uint64_t> elastic_run(const Scenario &s, double t_end) {
    const auto init = build_initial_state<Dim>(s, E::packing());
    auto engine = E::template make<Dim>(s, init);
    // Samples every 2.5 t_c: a whole number of MD steps of t_c/200.
    const double drift =
        support::worst_energy_drift(engine, kG, t_end, 2.5 * s.contact.contact_time);
    return {drift, engine.stats().collisions.total()};
}

TYPED_TEST(EnginesConserveEnergy, In3DBoxWithWalls) {
    Scenario s = support::elastic_bed(3, 40, 5e-5, 0.3);
    s.box = support::box_3d(5.0, 4.0);
    const auto [drift, collisions] = elastic_run<TypeParam, 3>(s, 2000 * 2.5 * 5e-5);
    EXPECT_LT(drift, TypeParam::energy_tolerance) << TypeParam::name;
    EXPECT_GT(collisions, 2000u) << TypeParam::name; // walls, plate and pairs all took part
}

TYPED_TEST(EnginesConserveEnergy, In3DCylinder) {
    Scenario s = support::elastic_bed(3, 40, 5e-5, 0.3);
    s.box = support::cylinder_3d(2.5);
    const auto init = build_initial_state<3>(s, TypeParam::packing());
    auto engine = TypeParam::template make<3>(s, init);
    const double drift =
        support::worst_energy_drift(engine, kG, 2000 * 2.5 * 5e-5, 2.5 * s.contact.contact_time);
    EXPECT_LT(drift, TypeParam::energy_tolerance) << TypeParam::name;
    const auto c = engine.stats().collisions;
    EXPECT_GT(c.wall, 300u) << TypeParam::name; // the curved wall took part
    EXPECT_GT(c.pair, 300u) << TypeParam::name;
    // Every bead stays inside the cylinder (to the largest overlap of the run).
    const auto snap = engine.snapshot();
    for (std::size_t i = 0; i < snap.size(); ++i) {
        const double rho =
            std::hypot(snap.position[i][0] - s.box.axis(), snap.position[i][1] - s.box.axis());
        EXPECT_LT(rho + 0.5 * snap.diameter[i], s.box.radius + 0.05 * kD0) << TypeParam::name;
    }
}

TYPED_TEST(EnginesConserveEnergy, In1DColumn) {
    Scenario s = support::elastic_bed(1, 8, 5e-5, 0.3);
    const auto [drift, collisions] = elastic_run<TypeParam, 1>(s, 2000 * 2.5 * 5e-5);
    EXPECT_LT(drift, TypeParam::energy_tolerance) << TypeParam::name;
    EXPECT_GT(collisions, 100u) << TypeParam::name;
}

} // namespace
} // namespace vibrobed
