// Defect 1 of the hardening issue: MD segfaulted (exit 139, in CellList<2>::find_pairs) for
// initial speeds of 1e13-1e19 m/s, when positions became enormous or non-finite and cell
// indices fell outside the grid. Now the cell list clamps every index into the grid and
// the engine checks the state before building neighbours: the run stops with a
// SimulationError (exit 3), never indexes outside memory. (The CLI refuses such speeds
// before running; these tests bypass it.)
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/rng.hpp"
#include "vibrobed/md/md_engine.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>

using namespace vibrobed;

namespace {

/// The paper's Fig. 5 bed as a lattice, with random velocities of RMS speed v.
void run_bed(double v, SideBoundary sides) {
    Scenario s;
    s.particles.count = 50;
    s.particles.diameter = 1e-3;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = v;
    s.box.width = 13e-3;
    s.box.sides = sides;
    s.drive = {1.55e-3, 40.0};
    s.contact = {0.92, 0.96, 7e-5};
    MdOptions o;
    o.timestep = 1e-6;
    const auto init = build_initial_state<2>(s);
    MdEngine<2> e(s, o, init);
    for (int k = 1; k <= 200; ++k) e.advance_to(k * 1e-5);
}

} // namespace

TEST(MdHugeSpeeds, StopWithASimulationErrorNotASegfault) {
    for (const double v : {1e12, 1e13, 1e15, 1e17, 1e19, 1e30, 1e300})
        for (const auto sides : {SideBoundary::walls, SideBoundary::periodic})
            EXPECT_THROW(run_bed(v, sides), SimulationError) << "v = " << v;
}

TEST(MdHugeSpeeds, CellListClampsEnormousAndNonFinitePositions) {
    // Positions far beyond any grid, and non-finite ones: every pair within reach is still
    // found among the ordinary beads, and nothing is indexed outside the grid.
    for (const double far : {1e13, 1e19, 1e300, std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()}) {
        std::vector<Vec<2>> r = {Vec<2>{{1e-3, 1e-3}}, Vec<2>{{1.9e-3, 1e-3}}, Vec<2>{{far, -far}},
                                 Vec<2>{{-far, far}}, Vec<2>{{5e-3, 5e-3}}};
        std::vector<double> d(r.size(), 1e-3);
        for (const bool periodic : {false, true}) {
            PeriodicDomain<2> dom;
            dom.periodic = {periodic, false};
            dom.period = {13e-3, 0.0};
            CellList<2> cl;
            std::vector<NeighbourPair<2>> pairs;
            cl.find_pairs(r, d, 0.5e-3, dom, pairs);
            bool found = false;
            for (const auto& p : pairs) found = found || (p.i == 0 && p.j == 1);
            EXPECT_TRUE(found) << far;
        }
    }
}
