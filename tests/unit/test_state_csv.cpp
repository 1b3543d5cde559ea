// The state CSV format (io/state_csv.hpp, docs/FORMATS.md): header by name, columns in any
// order, comments before the header, 1D/2D/3D columns and optional spin, errors naming the
// line and the column, and a bit-for-bit round trip of what vibrobed writes.
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/rng.hpp"
#include "vibrobed/io/state_csv.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>

using namespace vibrobed;

namespace {

std::string error_of(const std::string& text, int dim = 2) {
    try {
        (void)parse_state_csv(text, dim, "beads.csv");
    } catch (const InputError& e) {
        EXPECT_EQ(e.key().value_or(""), "particles.initial");
        EXPECT_EQ(e.value().value_or(""), "\"beads.csv\"");
        return e.what();
    }
    return "(no error)";
}

bool same_bits(double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// Doubles that stress shortest round-trip printing: random bit patterns of finite values,
/// subnormals, extremes, negative zero, and values with 17 significant digits.
double awkward(Rng& rng, std::size_t k) {
    switch (k % 6) {
    case 0:
        return std::numeric_limits<double>::denorm_min() * static_cast<double>(k + 1);
    case 1:
        return -0.0;
    case 2:
        return std::numeric_limits<double>::max() / static_cast<double>(k + 1);
    case 3:
        return 0.1 + 0.2 * static_cast<double>(k);
    default: {
        double x = 0.0;
        do {
            x = std::bit_cast<double>(rng.next());
        } while (!std::isfinite(x));
        return x;
    }
    }
}

template <int Dim> ParticleState<Dim> awkward_state(std::size_t n, bool spin) {
    Rng rng(7, RngStream::initial_positions);
    ParticleState<Dim> st;
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
        Vec<Dim> r{}, v{};
        for (std::size_t c = 0; c < static_cast<std::size_t>(Dim); ++c) {
            r[c] = awkward(rng, k++);
            v[c] = awkward(rng, k++);
        }
        st.position.push_back(r);
        st.velocity.push_back(v);
        st.diameter.push_back(std::abs(awkward(rng, k++)) + 1e-300);
        if (spin) {
            Spin<Dim> w{};
            for (auto& x : w) x = awkward(rng, k++);
            st.spin.push_back(w);
        }
    }
    return st;
}

template <int Dim> void expect_round_trip(bool spin) {
    const auto st = awkward_state<Dim>(60, spin);
    const std::string text = write_state_csv(st, {"written by a test", "# a second comment"});
    const StateFile f = parse_state_csv(text, Dim, "t.csv");
    ASSERT_EQ(f.beads, st.size());
    EXPECT_EQ(f.has_spin, spin && Dim > 1);
    const auto back = std::get<ParticleState<Dim>>(f.state);
    for (std::size_t i = 0; i < st.size(); ++i) {
        for (std::size_t c = 0; c < static_cast<std::size_t>(Dim); ++c) {
            EXPECT_TRUE(same_bits(back.position[i][c], st.position[i][c])) << i;
            EXPECT_TRUE(same_bits(back.velocity[i][c], st.velocity[i][c])) << i;
        }
        EXPECT_TRUE(same_bits(back.diameter[i], st.diameter[i])) << i;
        if (spin && Dim > 1)
            for (std::size_t c = 0; c < back.spin[i].size(); ++c)
                EXPECT_TRUE(same_bits(back.spin[i][c], st.spin[i][c])) << i;
    }
    // Writing what was read gives the same bytes.
    EXPECT_EQ(write_state_csv(back, {"written by a test", "# a second comment"}), text);
}

} // namespace

TEST(StateCsv, WrittenStatesReadBackBitForBit) {
    expect_round_trip<1>(false);
    expect_round_trip<2>(false);
    expect_round_trip<2>(true);
    expect_round_trip<3>(false);
    expect_round_trip<3>(true);
}

TEST(StateCsv, HeaderNamesColumnsInAnyOrderAfterComments) {
    // Defect: a header after a comment line was rejected.
    const auto f = parse_state_csv("# made by hand\n#\n\n vz , diameter,x,z ,vx\n"
                                   "-1.5,1e-3,2e-3,5e-4,0.25\n3,1e-3,4e-3,5e-4,0\n",
                                   2, "h.csv");
    ASSERT_EQ(f.beads, 2u);
    const auto& st = std::get<ParticleState<2>>(f.state);
    EXPECT_EQ(st.position[0][0], 2e-3);
    EXPECT_EQ(st.position[0][1], 5e-4);
    EXPECT_EQ(st.velocity[0][0], 0.25);
    EXPECT_EQ(st.velocity[0][1], -1.5);
    EXPECT_EQ(st.diameter[1], 1e-3);
    EXPECT_EQ(st.velocity[1][1], 3.0);
    EXPECT_TRUE(st.spin.empty());
}

TEST(StateCsv, AByteOrderMarkIsNotPartOfTheHeader) {
    // Spreadsheets write one; it gave 'unknown column "\xEF\xBB\xBFx"'.
    const auto f = parse_state_csv("\xEF\xBB\xBFx,z,vx,vz,diameter\n2e-3,5e-4,0,0,1e-3\n", 2, "b.csv");
    ASSERT_EQ(f.beads, 1u);
    EXPECT_EQ(std::get<ParticleState<2>>(f.state).position[0][0], 2e-3);
}

TEST(StateCsv, AFirstRowOfNumbersIsNotAHeader) {
    // Defect: "2e-3,5e-4,0,0,1e-3" contains a letter and was taken for a header, so a 3-bead
    // file ran with 2 beads. The header is required and names columns.
    const std::string rows = "2e-3,5e-4,0,0,1e-3\n4e-3,5e-4,0,0,1e-3\n6e-3,5e-4,0,0,1e-3\n";
    const auto msg = error_of(rows);
    EXPECT_NE(msg.find("line 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("unknown column \"2e-3\""), std::string::npos) << msg;
    EXPECT_EQ(parse_state_csv("x,z,vx,vz,diameter\n" + rows, 2, "b.csv").beads, 3u);
}

TEST(StateCsv, NonFiniteValuesNameTheLineAndColumn) {
    const std::string head = "# c\nx,z,vx,vz,diameter\n1e-3,5e-4,0,0,1e-3\n";
    for (const char* bad : {"nan", "inf", "-inf", "NaN", "infinity"}) {
        const auto msg = error_of(head + "1e-3,5e-4," + bad + ",0,1e-3\n");
        EXPECT_NE(msg.find("line 4, column vx"), std::string::npos) << msg;
        EXPECT_NE(msg.find("not a finite number"), std::string::npos) << msg;
    }
    auto msg = error_of(head + "1e-3,5e-4,0,zero,1e-3\n");
    EXPECT_NE(msg.find("line 4, column vz: \"zero\" is not a number"), std::string::npos) << msg;
    msg = error_of(head + "1e-3,5e-4,0,,1e-3\n");
    EXPECT_NE(msg.find("column vz"), std::string::npos) << msg;
    msg = error_of(head + "1e-3,5e-4,0,0\n");
    EXPECT_NE(msg.find("line 4: 4 fields, but the header names 5"), std::string::npos) << msg;
    msg = error_of(head + "1e-3,5e-4,0,0,1e-3,7\n");
    EXPECT_NE(msg.find("line 4: more than the header's 5 fields"), std::string::npos) << msg;
    msg = error_of(head + "1e-3,5e-4,0,0,1e-3x\n");
    EXPECT_NE(msg.find("column diameter"), std::string::npos) << msg;
}

TEST(StateCsv, HeaderErrors) {
    EXPECT_NE(error_of("x,z,vx,vz,diameter,colour\n").find("unknown column \"colour\""),
              std::string::npos);
    EXPECT_NE(error_of("x,z,vx,vz,x,diameter\n").find("\"x\" appears twice"), std::string::npos);
    EXPECT_NE(error_of("x,z,vx,diameter\n").find("lacks the column \"vz\""), std::string::npos);
    EXPECT_NE(
        error_of("x,y,z,vx,vy,vz,diameter,wx\n", 3).find("all of the spin columns wx, wy, wz"),
        std::string::npos);
    EXPECT_NE(error_of("z,vz,diameter,omega\n", 1).find("unknown column \"omega\""),
              std::string::npos);
    EXPECT_NE(error_of("x,y,z,vx,vy,vz,diameter\n", 2).find("unknown column \"y\""),
              std::string::npos);
    EXPECT_NE(error_of("# only comments\n").find("no header"), std::string::npos);
    EXPECT_NE(error_of("x,z,vx,vz,diameter\n").find("no beads"), std::string::npos);
    EXPECT_NE(error_of(std::string("x,z,vx,vz,diameter\n1,2,3\0,4,5\n", 29)).find("NUL"),
              std::string::npos);
}

TEST(StateCsv, SpinColumns) {
    const auto f2 =
        parse_state_csv("x,z,vx,vz,diameter,omega\n1e-3,5e-4,0,0,1e-3,-12.5\n", 2, "s.csv");
    EXPECT_TRUE(f2.has_spin);
    EXPECT_EQ(std::get<ParticleState<2>>(f2.state).spin.at(0)[0], -12.5);
    const auto f3 =
        parse_state_csv("wz,x,y,z,vx,vy,vz,diameter,wy,wx\n3,1,1,1,0,0,0,1,2,1\n", 3, "s.csv");
    const auto& w = std::get<ParticleState<3>>(f3.state).spin.at(0);
    EXPECT_EQ(w[0], 1.0);
    EXPECT_EQ(w[1], 2.0);
    EXPECT_EQ(w[2], 3.0);
    const auto f1 = parse_state_csv("z,vz,diameter\n5e-4,0,1e-3\n\r\n", 1, "c.csv");
    EXPECT_EQ(f1.beads, 1u);
}

TEST(StateCsv, DigestIdentifiesTheBytes) {
    const std::string a = "x,z,vx,vz,diameter\n1e-3,5e-4,0,0,1e-3\n";
    const std::string b = "x,z,vx,vz,diameter\n1e-3,5e-4,0,0,1.0e-3\n"; // same numbers
    EXPECT_EQ(parse_state_csv(a, 2, "a").digest, parse_state_csv(a, 2, "a").digest);
    EXPECT_NE(parse_state_csv(a, 2, "a").digest, parse_state_csv(b, 2, "b").digest);
    EXPECT_EQ(parse_state_csv(a, 2, "a").digest.size(), 16u);
    EXPECT_EQ(parse_state_csv(a, 2, "a").bytes, a.size());
}

TEST(StateCsv, ReadingIsLimitedInSize) {
    // /dev/zero is a file of NUL bytes without end: refused after one line's worth.
    try {
        (void)read_state_csv("/dev/zero", 2);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("longer than"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)read_state_csv("/nonexistent/beads.csv", 2), InputError);
    EXPECT_THROW((void)read_state_csv("/tmp", 2), InputError);
    // A 10^6-bead 3D file with spin in shortest round-trip form fits the limit: 10 fields of
    // at most 24 characters, commas and a newline.
    EXPECT_GT(max_state_csv_bytes, 1'000'000u * (10u * 24u + 10u));
}

// Messages show a file's name in full and UTF-8 as it is; a field's garbage is cut and its
// control characters and invalid bytes become '?' (so that a message stays one line).
TEST(StateCsv, MessagesShowNamesInFullAndUtf8AsItIs) {
    const std::string name = "/data/Messreihe Übergang/" + std::string(60, 'a') + "/kugeln.csv";
    try {
        (void)read_state_csv(name, 2);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.value().value_or(""), "\"" + name + "\"");
    }
    const auto msg = error_of("x,z,vx,vz,diameter\n1e-3,5e-4,0,\xc3\xa9\x01\xff,1e-3\n");
    EXPECT_NE(msg.find("\"\xc3\xa9??\" is not a number"), std::string::npos) << msg;
    const auto cut = error_of("x,z,vx,vz,diameter\n1e-3,5e-4,0," + std::string(50, 'q') + ",1e-3\n");
    EXPECT_NE(cut.find("\"" + std::string(40, 'q') + "...\""), std::string::npos) << cut;
}
