// One validation of the initial state for both engines (scenario/state_validation.hpp):
// each boundary, pair overlaps with the MD tolerance (0.1 d) and the ED one (rounding),
// periodic images, non-finite values, in 1D, 2D and 3D.
#include "vibrobed/core/error.hpp"
#include "vibrobed/scenario/state_validation.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>

using namespace vibrobed;

namespace {

constexpr double d = 1e-3;

Scenario box(double width = 10e-3) {
    Scenario s;
    s.particles.count = 2;
    s.particles.diameter = d;
    s.box.width = width;
    return s;
}

template <int Dim> ParticleState<Dim> beads(std::initializer_list<Vec<Dim>> positions) {
    ParticleState<Dim> st;
    for (const auto& r : positions) {
        st.position.push_back(r);
        st.velocity.push_back(Vec<Dim>{});
        st.diameter.push_back(d);
        st.mass.push_back(1e-6);
    }
    return st;
}

const StateCheck md{.overlap_tolerance = md_overlap_tolerance,
                    .value = "\"t.csv\"",
                    .engine = "MD",
                    .from_file = true};
const StateCheck ed{.overlap_tolerance = ed_overlap_tolerance,
                    .value = "\"t.csv\"",
                    .engine = "ED",
                    .from_file = true};

template <int Dim>
std::string problem(const Scenario& s, const ParticleState<Dim>& st, const StateCheck& c) {
    try {
        validate_initial_state<Dim>(s, st, c);
    } catch (const InputError& e) {
        EXPECT_EQ(e.key().value_or(""), "particles.initial");
        EXPECT_EQ(e.value().value_or(""), "\"t.csv\"");
        return e.what();
    }
    return "";
}

Vec<2> at(double x, double z) { return Vec<2>{{x, z}}; }

} // namespace

TEST(StateValidation, ARestingPairPassesBothEngines) {
    const auto st = beads<2>({at(2e-3, 0.5e-3), at(3e-3, 0.5e-3)}); // touching, on the plate
    EXPECT_EQ(problem(box(), st, md), "");
    EXPECT_EQ(problem(box(), st, ed), "");
}

TEST(StateValidation, BelowThePlate) {
    // Defect: MD ran a bead below the plate (z < d/2) and reported h_cm = 1.30 m.
    auto msg = problem(box(), beads<2>({at(2e-3, 0.2e-3)}), md);
    EXPECT_NE(msg.find("bead 0 (data row 1 of the file): z = 0.0002 m is below the plate"),
              std::string::npos)
        << msg;
    // MD tolerates 0.1 d of overlap with the plate (a final MD state rests in it); ED none.
    EXPECT_EQ(problem(box(), beads<2>({at(2e-3, 0.45e-3)}), md), "");
    EXPECT_NE(problem(box(), beads<2>({at(2e-3, 0.45e-3)}), ed).find("below the plate"),
              std::string::npos);
    // Without a plate (periodic vertical) there is nothing to be below.
    Scenario gas = box();
    gas.box.bottom = BottomBoundary::periodic;
    gas.box.top = TopBoundary::periodic;
    gas.box.height = 10e-3;
    EXPECT_EQ(problem(gas, beads<2>({at(2e-3, 0.2e-3)}), ed), "");
}

TEST(StateValidation, OutsideTheSideWalls) {
    auto msg = problem(box(), beads<2>({at(-1e-3, 2e-3)}), md);
    EXPECT_NE(msg.find("not between the side walls"), std::string::npos) << msg;
    msg = problem(box(), beads<2>({at(9.7e-3, 2e-3)}), ed);
    EXPECT_NE(msg.find("x = 0.0097 m"), std::string::npos) << msg;
    EXPECT_EQ(problem(box(), beads<2>({at(9.5e-3, 2e-3)}), ed), "");
    Scenario periodic = box();
    periodic.box.sides = SideBoundary::periodic;
    EXPECT_EQ(problem(periodic, beads<2>({at(9.9e-3, 2e-3)}), ed), "");
    // A periodic coordinate must be within one period of the cell.
    msg = problem(periodic, beads<2>({at(25e-3, 2e-3)}), ed);
    EXPECT_NE(msg.find("more than one period"), std::string::npos) << msg;
}

TEST(StateValidation, AboveTheLidAndFarAboveAnOpenTop) {
    Scenario lid = box();
    lid.box.top = TopBoundary::wall;
    lid.box.height = 5e-3;
    auto msg = problem(lid, beads<2>({at(2e-3, 4.8e-3)}), md);
    EXPECT_NE(msg.find("above the lid"), std::string::npos) << msg;
    EXPECT_EQ(problem(lid, beads<2>({at(2e-3, 4.5e-3)}), ed), "");
    msg = problem(box(), beads<2>({at(2e-3, 1e300)}), md);
    EXPECT_NE(msg.find("above the plate"), std::string::npos) << msg;
}

TEST(StateValidation, DiameterLargerThanTheBox) {
    auto st = beads<2>({at(2e-3, 2e-3)});
    st.diameter[0] = 20e-3;
    const auto msg = problem(box(), st, md);
    EXPECT_NE(msg.find("larger than the box width"), std::string::npos) << msg;
}

TEST(StateValidation, OverlappingBeads) {
    // Overlap of 0.05 d: accepted by MD (tolerance 0.1 d), refused by ED.
    const auto slight = beads<2>({at(2e-3, 2e-3), at(2.95e-3, 2e-3)});
    EXPECT_EQ(problem(box(), slight, md), "");
    auto msg = problem(box(), slight, ed);
    EXPECT_NE(msg.find("bead 0 (data row 1 of the file) and bead 1 overlap"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("ED allows no overlap"), std::string::npos) << msg;
    // 0.15 d is too much for MD as well.
    msg = problem(box(), beads<2>({at(2e-3, 2e-3), at(2.85e-3, 2e-3)}), md);
    EXPECT_NE(msg.find("overlap by"), std::string::npos) << msg;
    EXPECT_NE(msg.find("MD allows overlaps up to 0.1 d"), std::string::npos) << msg;
    // Touching within rounding passes ED.
    EXPECT_EQ(problem(box(), beads<2>({at(2e-3, 2e-3), at(3e-3 * (1 - 1e-15), 2e-3)}), ed), "");
    // Two beads at the same place among many others.
    ParticleState<2> many;
    for (int i = 0; i < 200; ++i) {
        many.position.push_back(at(0.5e-3 + (i % 9) * 1.05e-3, 0.5e-3 + (i / 9) * 1.05e-3));
        many.velocity.push_back({});
        many.diameter.push_back(d);
    }
    EXPECT_EQ(problem(box(), many, ed), "");
    many.position[150] = many.position[17];
    msg = problem(box(), many, ed);
    EXPECT_NE(msg.find("bead 17 (data row 18 of the file) and bead 150 overlap"), std::string::npos)
        << msg;
}

TEST(StateValidation, OverlapAcrossAPeriodicBoundary) {
    Scenario p = box();
    p.box.sides = SideBoundary::periodic;
    const auto msg = problem(p, beads<2>({at(0.2e-3, 2e-3), at(9.6e-3, 2e-3)}), ed);
    EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
    // Two cells only along a periodic axis: each neighbour is visited once, still found.
    Scenario narrow = box(2.5e-3);
    narrow.box.sides = SideBoundary::periodic;
    EXPECT_NE(problem(narrow, beads<2>({at(0.2e-3, 2e-3), at(2.0e-3, 2e-3)}), ed).find("overlap"),
              std::string::npos);
    EXPECT_EQ(problem(narrow, beads<2>({at(0.2e-3, 2e-3), at(1.25e-3, 2e-3)}), ed), "");
}

TEST(StateValidation, NonFiniteValues) {
    auto st = beads<2>({at(2e-3, 2e-3)});
    st.velocity[0][1] = std::numeric_limits<double>::infinity();
    EXPECT_NE(problem(box(), st, md).find("not finite"), std::string::npos);
    st = beads<2>({at(2e-3, std::nan(""))});
    EXPECT_NE(problem(box(), st, md).find("not finite"), std::string::npos);
    st = beads<2>({at(2e-3, 2e-3)});
    st.diameter[0] = -1e-3;
    EXPECT_NE(problem(box(), st, md).find("diameter = -0.001 m"), std::string::npos);
    st = beads<2>({at(2e-3, 2e-3)});
    st.mass[0] = 0.0;
    EXPECT_NE(problem(box(), st, md).find("mass"), std::string::npos);
}

TEST(StateValidation, OneAndThreeDimensions) {
    ParticleState<1> col;
    for (double z : {0.5e-3, 1.5e-3, 2.45e-3}) {
        col.position.push_back(Vec<1>{{z}});
        col.velocity.push_back({});
        col.diameter.push_back(d);
    }
    EXPECT_EQ(problem(box(), col, md), "");
    EXPECT_NE(problem(box(), col, ed).find("bead 1 (data row 2 of the file) and bead 2 overlap"),
              std::string::npos);
    ParticleState<3> sp;
    for (const auto& r : {Vec<3>{{2e-3, 2e-3, 0.5e-3}}, Vec<3>{{2e-3, 2.95e-3, 0.5e-3}}}) {
        sp.position.push_back(r);
        sp.velocity.push_back({});
        sp.diameter.push_back(d);
    }
    EXPECT_NE(problem(box(), sp, ed).find("overlap"), std::string::npos);
    EXPECT_EQ(problem(box(), sp, md), "");
    sp.position[1][1] = 10.2e-3;
    EXPECT_NE(problem(box(), sp, md).find("y = 0.0102 m is not between the side walls"),
              std::string::npos)
        << problem(box(), sp, md);
}
