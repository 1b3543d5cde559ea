// The laws both engines must obey alike, run once for each engine with its own tolerance
// (tests/support/engines.hpp): bounce heights on a resting plate fall by eps_w^2, an elastic
// bed keeps its energy (translational, rotational, potential and contact), and a periodic gas
// keeps its momentum, smooth or rough.
#include "support/engines.hpp"

#include <gtest/gtest.h>

#include <vector>

using namespace vibrobed;
using namespace vibrobed::test;

template <class E> class BothEngines : public ::testing::Test {};
using Engines = ::testing::Types<MdEngine<2>, EdEngine<2>, MdEngine<3>, EdEngine<3>>;
struct EngineNames {
    template <class E> static std::string GetName(int) {
        return std::string(EngineTraits<E>::name) + std::to_string(EngineTraits<E>::dim) + "d";
    }
};
TYPED_TEST_SUITE(BothEngines, Engines, EngineNames);

TYPED_TEST(BothEngines, BounceHeightsFallByWallRestitutionSquared) {
    // A bead dropped from 20 mm onto a resting plate: between bounces the flight is
    // ballistic, so the apex heights above contact follow h_{k+1} = eps_w^2 h_k (MD: up to the
    // O(x_max) shift of the contact).
    using T = EngineTraits<TypeParam>;
    constexpr int Dim = T::dim;
    Scenario s;
    s.dim = Dim;
    s.particles.count = 1;
    s.particles.diameter = 1e-3;
    s.box.width = 5e-3;
    s.box.depth = 5e-3;
    s.contact = ContactSpec::linear(0.9, 0.8, 2e-5);
    Vec<Dim> r{};
    for (int k = 0; k < Dim - 1; ++k) r[k] = 2.5e-3;
    r.z() = 0.5e-3 + 20e-3;
    auto e = T::make(s, one_bead<Dim>(s, r, Vec<Dim>{}));
    std::vector<double> apex;
    double prev_v = 0.0, t = 0.0;
    while (apex.size() < 4 && t < 1.0) {
        t += 2e-6;
        e.advance_to(t);
        const auto sn = e.snapshot();
        const double v = sn.velocity[0].z();
        if (prev_v > 0.0 && v <= 0.0) apex.push_back(sn.position[0].z() - 0.5e-3);
        prev_v = v;
    }
    ASSERT_EQ(apex.size(), 4u);
    for (std::size_t k = 1; k < apex.size(); ++k)
        EXPECT_NEAR(apex[k] / apex[k - 1] / 0.64, 1.0, T::bounce_tolerance + 1e-5) << "bounce " << k;
}

TYPED_TEST(BothEngines, ElasticBedConservesEnergy) {
    // eps = eps_w = 1, a resting plate, walls, gravity: sum (m v^2/2 + I w^2/2 + m g z) plus
    // the contacts' energy is conserved (ED: every event exactly, rounding only; MD: O(dt^2)
    // per contact, at dt = t_c/200).
    using T = EngineTraits<TypeParam>;
    constexpr int Dim = T::dim;
    Scenario s;
    s.dim = Dim;
    s.particles.count = Dim == 2 ? 50 : 60;
    s.particles.diameter = 1e-3;
    s.particles.initial = InitialPlacement::random;
    s.particles.random_height_factor = 3.0;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 0.3;
    s.box.width = Dim == 2 ? 13e-3 : 5e-3;
    s.box.depth = s.box.width;
    s.contact = ContactSpec::linear(1.0, 1.0, 7e-5);
    auto e = T::make(s, build_initial_state<Dim>(s), T::energy_steps_per_contact);
    const double e0 = total_energy(e.snapshot(), s.gravity);
    double worst = 0.0;
    for (double t = 1e-3; t <= 0.1 + 1e-12; t += 1e-3) {
        e.advance_to(t);
        worst = std::max(worst, std::abs(total_energy(e.snapshot(), s.gravity) - e0) / e0);
    }
    EXPECT_GT(e.stats().collisions.total(), 300u);
    EXPECT_LT(worst, T::energy_tolerance);
}

TYPED_TEST(BothEngines, PeriodicGasConservesMomentumSmoothAndRough) {
    // Pair collisions (contacts) conserve momentum: Newton's third law in MD, the impulse
    // rule in ED; also with friction (MD) and a tangential restitution (ED), where spins take
    // part. Inelastic: the gas cools.
    using T = EngineTraits<TypeParam>;
    constexpr int Dim = T::dim;
    for (bool rough : {false, true}) {
        Scenario s = periodic_gas(Dim, Dim == 2 ? 300 : 200, Dim == 2 ? 25e-3 : 10e-3, 0.8, 2e-5);
        if (rough) s.contact.friction = 0.5;
        auto init = build_initial_state<Dim>(s);
        std::unique_ptr<TypeParam> e;
        if constexpr (std::is_same_v<TypeParam, EdEngine<Dim>>) {
            EdOptions o;
            o.tc_model = false;
            o.tangential_restitution = rough ? 0.3 : -1.0;
            e = std::make_unique<TypeParam>(s, o, init);
        } else {
            e = std::make_unique<TypeParam>(T::make(s, init));
        }
        const auto [p0, scale0] = momentum(e->snapshot());
        const double k0 = kinetic_energy(e->snapshot());
        e->advance_to(0.01);
        const auto [p1, scale1] = momentum(e->snapshot());
        EXPECT_GT(e->stats().collisions.pair, 300u);
        for (int k = 0; k < Dim; ++k) EXPECT_NEAR(p1[k], p0[k], T::momentum_tolerance * scale0) << k;
        EXPECT_LT(kinetic_energy(e->snapshot()), k0);
        (void)scale1;
    }
}

TYPED_TEST(BothEngines, RoughElasticGasMovesEnergyIntoSpinsAndNeverGainsAny) {
    // eps = 1 with friction: ED with beta = +1 reverses the tangential contact velocity and
    // keeps all the energy (to rounding); MD's tangential spring (mu large, no tangential
    // damping) stores and returns energy while the contact holds, but what is left in it
    // when the normal force vanishes is dissipated by the Coulomb limit, so its energy can
    // only decrease (to O(dt^2)). Both move energy into the spins.
    using T = EngineTraits<TypeParam>;
    constexpr int Dim = T::dim;
    Scenario s = periodic_gas(Dim, Dim == 2 ? 200 : 150, Dim == 2 ? 20e-3 : 9e-3, 1.0, 2e-5);
    s.contact.friction = 1e6;
    auto init = build_initial_state<Dim>(s);
    std::unique_ptr<TypeParam> e;
    if constexpr (std::is_same_v<TypeParam, EdEngine<Dim>>) {
        EdOptions o;
        o.tc_model = false;
        o.tangential_restitution = 1.0;
        e = std::make_unique<TypeParam>(s, o, init);
    } else {
        e = std::make_unique<TypeParam>(T::make(s, init, T::energy_steps_per_contact));
    }
    const double e0 = total_energy(e->snapshot(), 0.0);
    e->advance_to(0.005);
    const auto sn = e->snapshot();
    EXPECT_GT(e->stats().collisions.pair, 100u);
    if constexpr (std::is_same_v<TypeParam, EdEngine<Dim>>)
        EXPECT_NEAR(total_energy(sn, 0.0) / e0, 1.0, T::energy_tolerance);
    else
        EXPECT_LT(total_energy(sn, 0.0) / e0, 1.0 + T::energy_tolerance);
    double rot = 0.0;
    for (std::size_t i = 0; i < sn.size(); ++i) rot += 0.5 * sn.inertia[i] * spin_norm2<Dim>(sn.spin[i]);
    EXPECT_GT(rot, 0.01 * e0);
}
