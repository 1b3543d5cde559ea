// MD threads and bead reordering: the same scenario gives the same bits for any number of
// threads (frictional and Hertz beds in 2D and 3D, periodic sides included), and keeping
// beads in cell order changes no physics: outputs stay in input order, and the contact
// histories (tangential springs of pairs and walls) follow the beads through every reorder.
//
// Small beds are split among threads here by lowering MdOptions::min_beads_per_thread (a
// production bed needs 4096 beads per thread); reorder_min_beads = 0 and reorder_interval =
// 1 reorder at every neighbour-list build, and a thin skin makes builds frequent.
#include "vibrobed/md/md_engine.hpp"

#include <cstring>
#include <gtest/gtest.h>
#include <numbers>

using namespace vibrobed;

namespace {

template <class T> bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every field of two states, bit for bit; the first that differs, or "".
template <int Dim> std::string first_difference(const MdState<Dim>& a, const MdState<Dim>& b) {
    for (std::size_t k = 0; k < a.r.size(); ++k)
        if (!same_bits(a.r[k], b.r[k])) return "r[" + std::to_string(k) + "]";
    for (std::size_t k = 0; k < a.w.size(); ++k)
        if (!same_bits(a.w[k], b.w[k])) return "w[" + std::to_string(k) + "]";
    if (!same_bits(a.acc, b.acc)) return "acc";
    if (!same_bits(a.ang_acc, b.ang_acc)) return "ang_acc";
    if (a.step != b.step || a.plate_step != b.plate_step) return "step";
    if (!same_bits(a.plate_sin, b.plate_sin) || !same_bits(a.plate_cos, b.plate_cos))
        return "plate";
    if (a.order != b.order) return "order";
    if (!same_bits(a.reference, b.reference)) return "reference";
    if (a.pair_start != b.pair_start || a.pair_partner != b.pair_partner ||
        a.pair_image != b.pair_image)
        return "pairs";
    if (a.pair_contact != b.pair_contact) return "pair_contact";
    if (!same_bits(a.pair_spring, b.pair_spring)) return "pair_spring";
    if (a.wall_contact != b.wall_contact) return "wall_contact";
    if (!same_bits(a.wall_spring, b.wall_spring)) return "wall_spring";
    if (a.builds != b.builds) return "builds";
    if (a.collisions.pair != b.collisions.pair || a.collisions.wall != b.collisions.wall ||
        a.collisions.plate != b.collisions.plate)
        return "collisions";
    if (!same_bits(a.max_overlap, b.max_overlap)) return "max_overlap";
    if (!same_bits(a.elastic_energy, b.elastic_energy)) return "elastic_energy";
    return "";
}

enum class Law { linear, hertz };

/// A driven frictional bed of n beads, several layers deep (f = 40 Hz, alpha = 10, beads
/// starting with random velocities, RMS 0.5 m/s, so that contacts and walls are busy from
/// the start).
Scenario frictional_bed(int dim, std::size_t n, Law law, bool periodic) {
    Scenario s;
    s.dim = dim;
    s.seed = 7;
    s.particles.count = n;
    s.particles.diameter = 1e-3;
    s.particles.polydispersity = 0.1;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 0.5;
    s.box.width = (dim == 2 ? 60.0 : 12.0) * 1e-3;
    if (periodic) s.box.sides = SideBoundary::periodic;
    const double f = 40.0, w = 2.0 * std::numbers::pi * f;
    s.drive = {10.0 * 9.81 / (w * w), f};
    s.contact = ContactSpec::linear(0.8, 0.9, 7e-5);
    if (law == Law::hertz) {
        s.contact.model = NormalLaw::hertz;
        s.contact.reference_speed = 1.0;
    }
    s.contact.friction = 0.5;
    s.contact.wall_friction = 0.3;
    s.contact.tangential_damping = 0.2;
    return s;
}

MdOptions test_options(std::size_t threads, Integrator integ = Integrator::gear5) {
    MdOptions o;
    o.timestep = 7e-5 / 50.0;
    o.integrator = integ;
    o.skin = 0.1e-3; // rebuilds (and reorders) every few dozen steps
    o.threads = threads;
    o.min_beads_per_thread = 40;
    o.reorder_interval = 1;
    o.reorder_min_beads = 0;
    return o;
}

template <int Dim>
MdEngine<Dim> run_for(const Scenario& s, const MdOptions& o, std::uint64_t steps) {
    MdEngine<Dim> e(s, o, build_initial_state<Dim>(s));
    while (e.steps() < steps) e.step();
    return e;
}

template <int Dim> void expect_same_bits_for_thread_counts(const Scenario& s, Integrator integ) {
    constexpr std::uint64_t steps = 1000;
    const auto one = run_for<Dim>(s, test_options(1, integ), steps);
    // The bed was really in contact, rebuilt and reordered (else the test proves nothing).
    ASSERT_GT(one.stats().collisions.pair, 100u);
    ASSERT_GT(one.stats().collisions.wall + one.stats().collisions.plate, 10u);
    ASSERT_GT(one.neighbour_list_builds(), 5u);
    std::size_t moved = 0;
    for (std::size_t k = 0; k < one.state().order.size(); ++k) moved += one.state().order[k] != k;
    ASSERT_GT(moved, s.particles.count / 2);
    for (const std::size_t threads : {2u, 3u}) {
        const auto many = run_for<Dim>(s, test_options(threads, integ), steps);
        ASSERT_EQ(many.threads(), threads); // split indeed
        EXPECT_EQ(first_difference(one.state(), many.state()), "") << threads << " threads";
    }
}

} // namespace

TEST(MdThreads, FrictionalBed2DSameBitsForAnyThreadCount) {
    expect_same_bits_for_thread_counts<2>(frictional_bed(2, 400, Law::linear, false),
                                          Integrator::gear5);
}

TEST(MdThreads, HertzBed2DWithPeriodicSidesSameBitsForAnyThreadCount) {
    expect_same_bits_for_thread_counts<2>(frictional_bed(2, 400, Law::hertz, true),
                                          Integrator::gear5);
}

TEST(MdThreads, VerletSameBitsForAnyThreadCount) {
    expect_same_bits_for_thread_counts<2>(frictional_bed(2, 400, Law::linear, false),
                                          Integrator::verlet);
}

TEST(MdThreads, FrictionalBed3DSameBitsForAnyThreadCount) {
    expect_same_bits_for_thread_counts<3>(frictional_bed(3, 400, Law::linear, false),
                                          Integrator::gear5);
}

TEST(MdThreads, HertzBed3DWithPeriodicSidesSameBitsForAnyThreadCount) {
    expect_same_bits_for_thread_counts<3>(frictional_bed(3, 400, Law::hertz, true),
                                          Integrator::gear5);
}

TEST(MdThreads, ResumedStateContinuesWithAnotherThreadCount) {
    // A state saved by a 1-thread engine and resumed on 3 threads continues bit for bit.
    const Scenario s = frictional_bed(2, 400, Law::linear, false);
    const auto whole = run_for<2>(s, test_options(1), 1200);
    auto half = run_for<2>(s, test_options(1), 600);
    MdEngine<2> resumed(s, test_options(3), build_initial_state<2>(s), half.state());
    while (resumed.steps() < 1200) resumed.step();
    EXPECT_EQ(first_difference(whole.state(), resumed.state()), "");
}

namespace {

/// Largest |x_reordered - x_plain| / d0 over beads and coordinates, in input order.
template <int Dim> double largest_position_difference(const Snapshot<Dim>& a, const Snapshot<Dim>& b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.position.size(); ++i)
        for (int k = 0; k < Dim; ++k)
            worst = std::max(worst, std::abs(a.position[i][k] - b.position[i][k]));
    return worst / 1e-3;
}

} // namespace

TEST(MdReorder, OutputsStayInInputOrderAndPhysicsIsUnchanged) {
    // The driven frictional bed, reordered at every build (about 50 builds here) or never.
    // Reordering changes only the order of the force sums, so the trajectories agree to
    // rounding (1.6e-12 d0 after 1000 steps when this test was written); a history lost or
    // misassigned at a reorder moves beads by far more (not negating the spring of a pair
    // whose roles swap gave 0.1 d0).
    const Scenario s = frictional_bed(2, 300, Law::linear, false);
    MdOptions plain = test_options(1);
    plain.reorder_interval = 0;
    const MdOptions reordered = test_options(2);
    constexpr std::uint64_t steps = 1000;
    const auto a = run_for<2>(s, plain, steps);
    const auto b = run_for<2>(s, reordered, steps);
    ASSERT_GT(b.neighbour_list_builds(), 20u);
    ASSERT_GT(a.stats().collisions.pair, 100u);
    std::size_t moved = 0;
    for (std::size_t k = 0; k < b.state().order.size(); ++k) moved += b.state().order[k] != k;
    ASSERT_GT(moved, 100u);
    for (std::size_t k = 0; k < a.state().order.size(); ++k) ASSERT_EQ(a.state().order[k], k);
    const auto sa = a.snapshot(), sb = b.snapshot();
    EXPECT_LT(largest_position_difference(sa, sb), 1e-8);
    EXPECT_EQ(sa.diameter, sb.diameter);
    EXPECT_EQ(b.diameters(), a.diameters());
    EXPECT_NEAR(sa.elastic_energy, sb.elastic_energy, 1e-6 * std::abs(sa.elastic_energy));
    EXPECT_EQ(a.stats().collisions.total(), b.stats().collisions.total());
}
