// The MD engine's curved cylinder wall (md/cylinder_wall.hpp in MdEngine's wall loop): the
// force of a bead pressed into the wall points to the axis with the wall spring's magnitude
// and stores K_w delta^2/2; a radial impact rebounds with eps_w; an elastic bead keeps its
// energy and its angular momentum about the axis; the extents of a 3D box are per axis; a
// bead that starts far from every face (so that the wall tests skip it at first) still
// meets each face it flies to.
#include "vibrobed/md/md_engine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>

namespace vibrobed {
namespace {

constexpr double kD0 = 1e-3;
constexpr double kR = 4e-3;

Scenario cylinder(double eps_w, double t_c) {
    Scenario s;
    s.dim = 3;
    s.particles.count = 1;
    s.particles.diameter = kD0;
    s.box.shape = BoxShape::cylinder;
    s.box.radius = kR;
    s.gravity = 0.0;
    s.contact = ContactSpec::linear(0.9, eps_w, t_c);
    return s;
}

ParticleState<3> one_bead(const Vec<3>& r, const Vec<3>& v) {
    ParticleState<3> st;
    st.position = {r};
    st.velocity = {v};
    st.diameter = {kD0};
    st.mass = {7850.0 * std::numbers::pi * kD0 * kD0 * kD0 / 6.0};
    return st;
}

MdOptions steps_of(double dt) {
    MdOptions o;
    o.timestep = dt;
    return o;
}

TEST(MdCylinder, ForcePointsToTheAxisWithTheWallSpringAndStoresItsEnergy) {
    const Scenario s = cylinder(0.96, 5e-5);
    const double delta = 2e-6; // overlap with the wall [m]
    for (double phi : {0.0, 0.7, std::numbers::pi / 4, 2.0, -2.6}) {
        const double rho = kR - 0.5 * kD0 + delta;
        const Vec<3> r{{kR + rho * std::cos(phi), kR + rho * std::sin(phi), 3 * kD0}};
        MdEngine<3> e(s, steps_of(1e-7), one_bead(r, Vec<3>{}));
        const double k_w = e.params().wall[0].stiffness;
        const double m = e.params().mass[0];
        const auto& a = e.state().acc; // initial accelerations: F/m at t = 0
        const double mag = k_w * delta / m;
        EXPECT_NEAR(a[0], -mag * std::cos(phi), 1e-9 * mag) << phi;
        EXPECT_NEAR(a[1], -mag * std::sin(phi), 1e-9 * mag) << phi;
        EXPECT_NEAR(a[2], 0.0, 1e-12 * mag) << phi;
        EXPECT_NEAR(e.snapshot().elastic_energy, 0.5 * k_w * delta * delta,
                    1e-9 * 0.5 * k_w * delta * delta)
            << phi;
    }
    // A bead clear of the wall feels nothing.
    MdEngine<3> clear(s, steps_of(1e-7),
                      one_bead(Vec<3>{{kR + 1e-3, kR - 1e-3, 3 * kD0}}, Vec<3>{}));
    EXPECT_EQ(clear.state().acc[0], 0.0);
    EXPECT_EQ(clear.state().acc[1], 0.0);
}

TEST(MdCylinder, RadialImpactReboundsWithTheWallRestitution) {
    // Head-on along a radius at 0.5 m/s: the tangent plane is the flat wall of the same
    // law, so the rebound speed is eps_w times the impact speed (dt = t_c/200).
    const double t_c = 5e-5, eps_w = 0.8;
    const Scenario s = cylinder(eps_w, t_c);
    const double phi = 1.1, v0 = 0.5;
    const Vec<3> n{{std::cos(phi), std::sin(phi), 0.0}};
    const Vec<3> r{{kR + 2e-3 * n[0], kR + 2e-3 * n[1], 3 * kD0}};
    MdEngine<3> e(s, steps_of(t_c / 200), one_bead(r, n * v0));
    e.advance_to(1e-2); // flight to the wall (1.5e-3 m at 0.5 m/s), contact, back
    const auto snap = e.snapshot();
    const double vr = dot(snap.velocity[0], n);
    EXPECT_NEAR(vr, -eps_w * v0, 2e-3 * v0);
    // The rebound is along the same radius.
    const Vec<3> vt = snap.velocity[0] - n * vr;
    EXPECT_LT(norm(vt), 1e-9 * v0);
    EXPECT_EQ(e.stats().collisions.wall, 1u);
}

TEST(MdCylinder, ElasticBeadConservesEnergyAndAngularMomentum) {
    // eps_w = 1 (no dashpot): a bead going round the inside of the wall. The force is
    // central (along -rho), so L_z = m (x v_y - y v_x) about the axis is conserved exactly
    // in the continuum, and the energy K + K_w delta^2/2 is.
    const double t_c = 5e-5;
    const Scenario s = cylinder(1.0, t_c);
    MdEngine<3> e(s, steps_of(t_c / 200),
                  one_bead(Vec<3>{{kR + 1e-3, kR, 3 * kD0}}, Vec<3>{{0.3, 0.4, 0.0}}));
    auto energy_and_lz = [&] {
        const auto sn = e.snapshot();
        const auto& v = sn.velocity[0];
        const double x = sn.position[0][0] - kR, y = sn.position[0][1] - kR;
        return std::pair{0.5 * sn.mass[0] * norm2(v) + sn.elastic_energy,
                         sn.mass[0] * (x * v[1] - y * v[0])};
    };
    const auto [e0, l0] = energy_and_lz();
    double worst_e = 0.0, worst_l = 0.0;
    for (int k = 1; k <= 200; ++k) {
        e.advance_to(k * 5000 * (t_c / 200));
        const auto [e1, l1] = energy_and_lz();
        worst_e = std::max(worst_e, std::abs(e1 - e0) / e0);
        worst_l = std::max(worst_l, std::abs(l1 - l0) / std::abs(l0));
    }
    EXPECT_GT(e.stats().collisions.wall, 15u);
    EXPECT_LT(worst_e, 1e-4);
    EXPECT_LT(worst_l, 1e-9);
}

TEST(MdBox3D, WallsSitAtTheWidthAlongXAndTheDepthAlongY) {
    // A 3D box 6 d0 wide and 3 d0 deep: a bead pressed against x = W and one against y = D
    // feel the wall there (the depth is not the width).
    Scenario s;
    s.dim = 3;
    s.particles.count = 2;
    s.particles.diameter = kD0;
    s.box.width = 6 * kD0;
    s.box.depth = 3 * kD0;
    s.gravity = 0.0;
    s.contact = ContactSpec::linear(0.9, 0.96, 5e-5);
    ParticleState<3> st = one_bead(Vec<3>{{6e-3 - 0.5e-3 + 1e-6, 1.5e-3, 3e-3}}, Vec<3>{});
    st.position.push_back(Vec<3>{{2e-3, 3e-3 - 0.5e-3 + 1e-6, 3e-3}});
    st.velocity.push_back(Vec<3>{});
    st.diameter.push_back(kD0);
    st.mass.push_back(st.mass[0]);
    MdEngine<3> e(s, steps_of(1e-7), st);
    const auto& a = e.state().acc;
    EXPECT_LT(a[0], 0.0); // bead 0 pushed back from x = W
    EXPECT_EQ(a[1], 0.0);
    EXPECT_EQ(a[3], 0.0);
    EXPECT_LT(a[4], 0.0);                            // bead 1 pushed back from y = D
    EXPECT_NEAR(a[0], a[4], 1e-12 * std::abs(a[0])); // the same overlap, the same force
}

TEST(MdBox, ABeadStartingFarFromEveryFaceMeetsEachOneItFliesTo) {
    // Elastic walls, lid and resting plate, no gravity: a bead launched from the middle of a
    // 2D box 20 d0 x 20 d0 and of a 3D box 20 x 16 x 20 d0 keeps its speed and stays inside
    // (by less than its largest overlap) through many reflections, on every face. The wall
    // tests skip beads more than a skin from every face at the last neighbour-list build,
    // so a missed list update would let the bead leave the box.
    auto check = [](auto dim_tag, const auto& v0) {
        constexpr int Dim = decltype(dim_tag)::value;
        Scenario s;
        s.dim = Dim;
        s.particles.count = 1;
        s.particles.diameter = kD0;
        s.box.width = 20 * kD0;
        if constexpr (Dim == 3) s.box.depth = 16 * kD0;
        s.box.top = TopBoundary::wall;
        s.box.height = 20 * kD0;
        s.gravity = 0.0;
        s.contact = ContactSpec::linear(0.9, 1.0, 5e-5);
        ParticleState<Dim> st;
        Vec<Dim> r{};
        for (int k = 0; k < Dim; ++k) r[k] = 8 * kD0 + 0.7 * kD0 * k;
        st.position = {r};
        st.velocity = {v0};
        st.diameter = {kD0};
        st.mass = {7850.0 * std::numbers::pi * kD0 * kD0 * kD0 / 6.0};
        MdEngine<Dim> e(s, steps_of(5e-5 / 50), st);
        const double speed = norm(v0);
        double worst_out = 0.0, worst_speed = 0.0;
        for (int k = 1; k <= 400; ++k) {
            e.advance_to(k * 5e-4);
            const auto sn = e.snapshot();
            for (int c = 0; c < Dim; ++c) {
                const double hi = c == Dim - 1 ? s.box.height : s.box.extent(c);
                const double x = sn.position[0][c];
                worst_out = std::max({worst_out, 0.5 * kD0 - x, x - (hi - 0.5 * kD0)});
            }
            if (sn.elastic_energy == 0.0)
                worst_speed = std::max(worst_speed, std::abs(norm(sn.velocity[0]) - speed) / speed);
        }
        // 0.2 s at about 0.8 m/s: 160 mm of flight, about 8 reflections per axis.
        const auto hits = e.stats().collisions;
        EXPECT_GE(hits.wall, static_cast<std::uint64_t>(Dim == 3 ? 10 : 5)) << Dim;
        EXPECT_GE(hits.plate, 3u) << Dim;
        // No overlap beyond the elastic maximum x_max = v_n / omega_w of the fastest normal
        // component (omega_w^2 = K_w / m; about 1.1% d0 here); a face missed by the wall
        // tests would let the bead out by far more.
        double vn = 0.0;
        for (int c = 0; c < Dim; ++c) vn = std::max(vn, std::abs(v0[c]));
        const double x_max = vn / std::sqrt(e.params().wall[0].stiffness / e.params().mass[0]);
        EXPECT_LT(worst_out, 1.01 * x_max) << Dim;
        EXPECT_LT(worst_speed, 1e-3) << Dim; // Gear-5 at t_c/50: about 1e-5 per reflection
    };
    check(std::integral_constant<int, 2>{}, Vec<2>{{0.37, 0.71}});
    check(std::integral_constant<int, 3>{}, Vec<3>{{0.37, -0.29, 0.63}});
}

} // namespace
} // namespace vibrobed
