// The LAMMPS export and import without running LAMMPS: the deck's coefficients against
// vibrobed's contact model (docs/lammps.md), the refusals, the step plan, the Tsuji
// coefficient, and the import's measurement against the sampler run on the same snapshots.
#include "vibrobed/contact/contact_model.hpp"
#include "vibrobed/contact/hertz.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/lammps/lammps_export.hpp"
#include "vibrobed/lammps/lammps_import.hpp"
#include "vibrobed/lammps/lammps_run.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/observe/sampler.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <regex>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace vibrobed {
namespace {

const char* kPaperBed = R"(
[particles]
count = 50
diameter = 1.0e-3
[box]
width = 13.0e-3
[drive]
frequency = 40.0
acceleration = 10.0
[contact]
restitution = 0.92
wall_restitution = 0.96
contact_time = 7.0e-5
[md]
timestep = 1.0e-6
[run]
transient_cycles = 3
measure_cycles = 10
)";

RunConfig paper(const std::vector<std::string>& sets = {}) {
    return parse_scenario(kPaperBed, ".", sets);
}

/// The numbers after `prefix` on the deck's line that starts with it.
std::vector<double> numbers_after(const std::string& deck, const std::string& prefix) {
    std::istringstream in(deck);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind(prefix, 0) != 0) continue;
        std::vector<double> out;
        std::istringstream words(line.substr(prefix.size()));
        for (std::string w; words >> w;) {
            char* end = nullptr;
            const double v = std::strtod(w.c_str(), &end);
            if (end && *end == '\0') out.push_back(v);
        }
        return out;
    }
    ADD_FAILURE() << "no line starting with " << prefix;
    return {};
}

bool has_line(const std::string& deck, const std::string& prefix) {
    std::istringstream in(deck);
    for (std::string line; std::getline(in, line);)
        if (line.rfind(prefix, 0) == 0) return true;
    return false;
}

TEST(LammpsExport, LinearLawMapsOntoHookeWithTwiceTheDampingRate) {
    const RunConfig c = paper();
    const LammpsDeck deck = make_lammps_deck(c);
    const MdContactModel m = make_md_contact_model(c.scenario);
    // gran/hooke Kn Kt gamma_n gamma_t xmu dampflag: F = Kn delta - m_eff gamma_n v_n, m_eff =
    // m_red; vibrobed: K delta - gamma (2 m_red) v_n.
    const auto pair = numbers_after(deck.input, "pair_style      gran/hooke ");
    ASSERT_EQ(pair.size(), 6u);
    EXPECT_EQ(pair[0], m.pair.stiffness);
    EXPECT_EQ(pair[2], 2.0 * m.pair.damping);
    EXPECT_EQ(pair[1], 0.0);
    EXPECT_EQ(pair[4], 0.0);
    // The paper's numbers (docs/lammps-comparison.md): 4142.36 N/m and 2 x 1191.17 1/s.
    EXPECT_NEAR(pair[0], 4142.36, 0.01);
    EXPECT_NEAR(pair[2], 2382.33, 0.01);
    // Walls and plate: their own K_w = m (omega^2 + gamma_w^2), gamma_n = 2 gamma_w: a wall
    // contact lasts t_c with restitution eps_w (docs/physics.md).
    const auto plate = numbers_after(deck.input, "fix             vb_plate all wall/gran hooke ");
    ASSERT_GE(plate.size(), 8u);
    const double mass = c.scenario.mass_of(1e-3);
    const double omega = std::numbers::pi / 7e-5;
    const double gw = -std::log(0.96) / 7e-5;
    EXPECT_NEAR(plate[0], mass * (omega * omega + gw * gw), 1e-9 * plate[0]);
    EXPECT_NEAR(plate[2], 2.0 * gw, 1e-12 * plate[2]);
    EXPECT_NEAR(plate[0], 8280.28, 0.01);
    // yplane -A0 NULL wiggle y A0 T.
    const double a0 = 10.0 * 9.81 / std::pow(2.0 * std::numbers::pi * 40.0, 2);
    EXPECT_NEAR(plate[6], -a0, 1e-15);
    EXPECT_NEAR(plate[7], a0, 1e-15);
    EXPECT_NEAR(plate[8], 1.0 / 40.0, 1e-15);
    const auto side = numbers_after(deck.input, "fix             vb_wall_x all wall/gran hooke ");
    ASSERT_EQ(side.size(), 8u);
    EXPECT_EQ(side[0], plate[0]);
    EXPECT_EQ(side[7], 13e-3);
    EXPECT_TRUE(has_line(deck.input, "fix             vb_gravity all gravity 9.81 vector 0 -1 0"));
    EXPECT_TRUE(has_line(deck.input, "fix             vb_2d all enforce2d"));
    EXPECT_TRUE(has_line(deck.input, "boundary        f fm p"));
}

TEST(LammpsExport, FrictionMapsOntoHookeHistoryWithExplicitTangentialDamping) {
    const RunConfig c = paper({"contact.friction=0.5", "contact.wall_friction=0.3",
                               "contact.tangential_damping=100.0"});
    const MdContactModel m = make_md_contact_model(c.scenario);
    const LammpsDeck deck = make_lammps_deck(c);
    const auto pair = numbers_after(deck.input, "pair_style      gran/hooke/history ");
    ASSERT_EQ(pair.size(), 6u);
    EXPECT_EQ(pair[0], m.pair.stiffness);
    EXPECT_NEAR(pair[1], 2.0 / 7.0 * m.pair.stiffness, 1e-12 * pair[0]);
    EXPECT_EQ(pair[2], 2.0 * m.pair.damping);
    // vibrobed: -gamma_t m_ij g_t with m_ij = 2 m_red; LAMMPS: -m_eff gamma_t g_t.
    EXPECT_EQ(pair[3], 200.0);
    EXPECT_EQ(pair[4], 0.5);
    EXPECT_EQ(pair[5], 1.0);
    const auto plate = numbers_after(deck.input, "fix             vb_plate all wall/gran hooke/history ");
    ASSERT_GE(plate.size(), 6u);
    EXPECT_NEAR(plate[1], 2.0 / 7.0 * plate[0], 1e-12 * plate[0]);
    EXPECT_EQ(plate[3], 200.0);
    EXPECT_EQ(plate[4], 0.3);
    // Without tangential damping it is 0, not LAMMPS's default gamma_n / 2.
    const LammpsDeck d0 = make_lammps_deck(paper({"contact.friction=0.5"}));
    const auto p0 = numbers_after(d0.input, "pair_style      gran/hooke/history ");
    ASSERT_EQ(p0.size(), 6u);
    EXPECT_EQ(p0[3], 0.0);
    EXPECT_EQ(p0[5], 0.0);
}

TEST(LammpsExport, TsujiCoefficientGivesVibrobedsAlpha) {
    for (double eps : {0.5, 0.8, 0.92, 0.96, 0.99, 0.9999}) {
        const double alpha = hertz_collision_for_restitution(eps).damping;
        const double e = lammps_tsuji_coefficient(alpha);
        // The polynomial's own rounding (terms up to 27) limits alpha to ~1e-15 absolute.
        EXPECT_NEAR(lammps_tsuji_alpha(e), alpha, 2e-14) << eps;
    }
    // LAMMPS's polynomial at e = eps is alpha / sqrt(2) of the calibrated alpha to 1.5%:
    // given the restitution itself LAMMPS would damp too little (docs/lammps.md).
    for (double eps : {0.5, 0.92}) {
        const double alpha = hertz_collision_for_restitution(eps).damping;
        EXPECT_NEAR(lammps_tsuji_alpha(eps) * std::sqrt(2.0) / alpha, 1.0, 0.015) << eps;
    }
    // Strong damping needs e < 0, which LAMMPS takes: the polynomial keeps decreasing.
    const double a01 = hertz_collision_for_restitution(0.1).damping;
    EXPECT_LT(lammps_tsuji_coefficient(a01), 0.0);
}

TEST(LammpsExport, HertzMapsOntoPairGranular) {
    const RunConfig c = paper({"contact.model=\"hertz\"", "contact.friction=0.4",
                               "contact.poisson_ratio=0.3"});
    const MdContactModel m = make_md_contact_model(c.scenario);
    const LammpsDeck deck = make_lammps_deck(c);
    EXPECT_TRUE(has_line(deck.input, "pair_style      granular"));
    const auto coeff = numbers_after(deck.input, "pair_coeff      * * hertz ");
    ASSERT_EQ(coeff.size(), 5u);
    EXPECT_EQ(coeff[0], m.pair.stiffness); // (4/3) E*: F = kn sqrt(R* delta) delta
    EXPECT_NEAR(lammps_tsuji_alpha(coeff[1]), m.pair.damping, 1e-13);
    EXPECT_EQ(coeff[2], m.pair.tangential_stiffness); // 8 G*: k_t sqrt(R* delta)
    EXPECT_EQ(coeff[3], 0.0);
    EXPECT_EQ(coeff[4], 0.4);
    EXPECT_NE(deck.input.find("tangential mindlin"), std::string::npos);
    EXPECT_NE(deck.input.find("damping tsuji"), std::string::npos);
    const auto plate = numbers_after(deck.input, "fix             vb_plate all wall/gran granular hertz ");
    const ContactCoefficients w = m.wall(c.scenario.mass_of(1e-3), 0.5e-3);
    ASSERT_GE(plate.size(), 5u);
    EXPECT_EQ(plate[0], w.stiffness);
    EXPECT_NEAR(lammps_tsuji_alpha(plate[1]), m.wall_damping, 1e-13);
    EXPECT_EQ(plate[2], w.tangential_stiffness);
}

TEST(LammpsExport, RefusesWhatLammpsCannotExpressNamingTheKey) {
    auto key_of = [](const RunConfig& c) {
        const auto p = lammps_problems(c);
        return p.empty() ? std::string("(none)") : p.front().key().value_or("(no key)");
    };
    EXPECT_EQ(key_of(paper()), "(none)");
    EXPECT_EQ(key_of(paper({"engine=\"ed\""})), "engine");
    // One wall stiffness per fix wall/gran; the linear wall spring is per bead.
    EXPECT_EQ(key_of(paper({"particles.polydispersity=0.2"})), "particles.polydispersity");
    // ... which periodic sides without a plate do not need.
    EXPECT_EQ(key_of(parse_scenario(R"(
[particles]
count = 30
polydispersity = 0.2
initial = "random"
[box]
width = 20e-3
sides = "periodic"
bottom = "periodic"
top = "periodic"
height = 20e-3
[gravity]
g = 0.0
[contact]
restitution = 0.9
contact_time = 1e-5
[run]
cycle_period = 1e-3
measure_cycles = 10
)")),
              "(none)");
    // Hertz from E and nu has one wall stiffness for every bead (set here directly: the
    // scenario parser asks MD for a contact time).
    {
        RunConfig h = paper({"particles.polydispersity=0.2", "contact.model=\"hertz\""});
        h.scenario.contact.youngs_modulus = 1e9;
        h.scenario.contact.poisson_ratio = 0.3;
        h.scenario.contact.contact_time = 0.0;
        EXPECT_EQ(key_of(h), "(none)");
        h.scenario.contact.youngs_modulus.reset();
        h.scenario.contact.poisson_ratio.reset();
        h.scenario.contact.contact_time = 7e-5;
        EXPECT_EQ(key_of(h), "particles.polydispersity");
    }
    EXPECT_EQ(key_of(paper({"contact.friction=0.5", "particles.inertia_factor=0.3"})),
              "particles.inertia_factor");
    EXPECT_EQ(key_of(paper({"contact.friction=0.5", "particles.inertia_factor=0.5"})), "(none)");
    EXPECT_EQ(key_of(paper({"contact.model=\"hertz\"", "contact.friction=0.4",
                            "contact.poisson_ratio=0.3", "contact.tangential_damping=10.0"})),
              "contact.tangential_damping");
    // The deck is one run command, whose step count LAMMPS reads as an int: a quarter cycle
    // and the cycles fit 2^31 - 1 steps, one cycle more does not.
    {
        const std::int64_t spc = make_lammps_deck(paper()).plan.steps_per_cycle;
        const std::int64_t most = (2147483647 - spc / 4) / spc;
        const auto measure = [](std::int64_t m) {
            return "run.measure_cycles=" + std::to_string(m);
        };
        EXPECT_EQ(key_of(paper({"run.transient_cycles=100", measure(most - 100)})), "(none)");
        EXPECT_EQ(key_of(paper({"run.transient_cycles=100", measure(most - 99)})),
                  "run.measure_cycles");
    }
    // The message is the one-line "key = value: rule".
    try {
        check_lammps_export(paper({"particles.polydispersity=0.2"}));
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("particles.polydispersity = 0.2: ", 0), 0u) << e.what();
    }
}

// A bed that starts from a state CSV is exported with the file's beads (positions,
// velocities, diameters), not refused or rebuilt as a packing.
TEST(LammpsExport, AStateCsvStartIsExportedWithItsBeads) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("vibrobed_lammps_csv_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    const auto csv = dir / "start.csv";
    {
        std::ofstream out(csv);
        out << "x,z,vx,vz,diameter\n"
               "0.002,0.0005,0.25,-0.5,0.001\n"
               "0.004,0.0005,0,0,0.001\n"
               "0.003,0.00137,0,0,0.001\n";
    }
    std::string text = kPaperBed;
    text.replace(text.find("count = 50"), 10, "initial = \"" + csv.string() + "\"");
    const LammpsDeck deck = make_lammps_deck(parse_scenario(text, dir.string()));
    std::filesystem::remove_all(dir);
    EXPECT_EQ(deck.plan.beads, 3);
    // atom_style sphere: id type diameter density x y z; then the Velocities section.
    const auto atom = numbers_after(deck.data, "1 1 ");
    ASSERT_GE(atom.size(), 5u);
    EXPECT_EQ(atom[0], 0.001);
    EXPECT_EQ(atom[2], 0.002);
    EXPECT_EQ(atom[3], 0.0005);
    const auto third = numbers_after(deck.data, "3 1 ");
    ASSERT_GE(third.size(), 5u);
    EXPECT_EQ(third[2], 0.003);
    EXPECT_EQ(third[3], 0.00137);
    const auto vel = deck.data.substr(deck.data.find("Velocities"));
    EXPECT_NE(vel.find("1 0.25 -0.5 0"), std::string::npos) << vel.substr(0, 200);
}

TEST(LammpsExport, PlanPutsEverySampleOnAStepAndThePlateInPhase) {
    for (const auto& sets : std::vector<std::vector<std::string>>{
             {}, {"run.samples_per_cycle=3"}, {"output.profile_phases=\"all\""},
             {"run.samples_per_cycle=5", "output.profile_phases=\"all\"", "run.measure_cycles=7"}}) {
        const RunConfig c = paper(sets);
        const LammpsPlan p = make_lammps_deck(c).plan;
        // A quarter cycle is a whole number of steps and the plate fix starts there.
        EXPECT_EQ(p.steps_per_cycle % 4, 0);
        EXPECT_EQ(p.hold_steps * 4, p.steps_per_cycle);
        EXPECT_EQ(p.zero_step, p.start_step + p.hold_steps);
        EXPECT_NEAR(p.timestep * static_cast<double>(p.steps_per_cycle), 0.025, 1e-15);
        // vibrobed's step, or a shorter one by at most 3 steps per sample.
        const double dt = resolved_md_options(c).timestep;
        EXPECT_LE(p.timestep, dt * (1.0 + 1e-12));
        EXPECT_GT(p.timestep, dt * 0.99);
        // fix ave/time samples every steps_per_sample steps: s0 is a multiple.
        EXPECT_EQ(p.first_sample_step % p.steps_per_sample, 0);
        EXPECT_EQ(p.first_sample_step,
                  p.zero_step + p.transient_cycles * p.steps_per_cycle);
        // fix ave/histo's windows end on multiples of C cycles and begin at s0.
        const std::int64_t window = p.profile_cycles_per_output * p.steps_per_cycle;
        const std::int64_t last = p.profile_all_phases ? window - p.steps_per_sample
                                                       : window - p.steps_per_cycle;
        EXPECT_EQ((p.first_sample_step + last) % window, 0);
        EXPECT_EQ(p.measure_cycles % p.profile_cycles_per_output, 0);
        // The wiggle at the first integrated step: lo + A (1 - cos(omega (n - start) dt)).
        const double a0 = c.scenario.drive.amplitude;
        const double w = 2.0 * std::numbers::pi / p.period;
        const double arg = w * static_cast<double>(p.zero_step - p.start_step) * p.timestep;
        EXPECT_NEAR(-a0 + a0 - a0 * std::cos(arg), 0.0, 1e-18);
        EXPECT_NEAR(a0 * w * std::sin(arg), a0 * w, 1e-12);
    }
}

/// A stateless engine whose snapshot at time t is a deterministic scramble of t: a check of
/// the import's bookkeeping against the sampler's, independent of any physics. It keeps
/// every snapshot it hands out, so that the test reduces the very same numbers (a
/// recomputed snapshot may differ in the last bit where the compiler contracts a
/// multiply-add differently at another call site, and the scramble amplifies that).
template <int Dim> class ScrambleEngine {
  public:
    static constexpr int dim = Dim;
    explicit ScrambleEngine(std::size_t n) : n_(n) {}
    void advance_to(double t) { t_ = t; }
    [[nodiscard]] double time() const { return t_; }
    [[nodiscard]] EngineStats stats() const { return {}; }
    [[nodiscard]] Snapshot<Dim> snapshot() const {
        Snapshot<Dim> s;
        s.time = t_;
        for (std::size_t i = 0; i < n_; ++i) {
            auto f = [&](double a) {
                const double x = std::sin(1e4 * t_ * (a + 0.37 * static_cast<double>(i)) + a * static_cast<double>(i));
                return x;
            };
            Vec<Dim> r{}, v{};
            for (int k = 0; k < Dim; ++k) {
                r[k] = 0.01 * (1.0 + f(1.3 + k));
                v[k] = f(2.1 + k);
            }
            r.z() = 0.015 * (1.0 + f(0.7)) - 0.002 + (i == 0 ? 0.04 * std::abs(f(5.5)) : 0.0);
            s.position.push_back(r);
            s.velocity.push_back(v);
            Spin<Dim> w{};
            for (std::size_t k = 0; k < w.size(); ++k) w[k] = 100.0 * f(3.3 + static_cast<double>(k));
            s.spin.push_back(w);
            const double d = 1e-3 * (1.0 + 0.1 * f(4.4));
            s.diameter.push_back(d);
            s.mass.push_back(7850.0 * std::numbers::pi * d * d * d / 6.0);
            s.inertia.push_back(0.4 * s.mass.back() * 0.25 * d * d);
        }
        taken_.push_back(s);
        return s;
    }
    /// Every snapshot handed out, in order.
    [[nodiscard]] const std::vector<Snapshot<Dim>>& taken() const { return taken_; }

  private:
    std::size_t n_;
    double t_ = 0.0;
    mutable std::vector<Snapshot<Dim>> taken_;
};

template <int Dim> void import_matches_sampler(bool all_phases) {
    LammpsPlan p;
    p.dim = Dim;
    p.period = 0.02;
    p.samples_per_cycle = 4;
    p.steps_per_sample = 10;
    p.steps_per_cycle = 40;
    p.transient_cycles = 3;
    p.measure_cycles = 16;
    p.first_sample_step = 1000;
    p.profile_bins = 20;
    p.profile_initial_height = 0.01;
    p.profile_doublings = 4;
    p.profile_all_phases = all_phases;
    p.profile_cycles_per_output = 4;
    p.beads = 7;
    p.gravity = 9.81;
    SamplingPlan sp;
    sp.period = p.period;
    sp.transient_cycles = 3;
    sp.measure_cycles = 16;
    sp.samples_per_cycle = 4;
    sp.gravity = 9.81;
    sp.profile_bins = 20;
    sp.profile_initial_height = 0.01;
    sp.profile_all_phases = all_phases;
    ScrambleEngine<Dim> engine(7);
    const Measurement a = sample(engine, sp, [](const auto&, std::size_t) {}, [](double) {});

    // What the deck makes LAMMPS write for the same snapshots.
    std::vector<LammpsSample> rows;
    LammpsHistogram h;
    const std::size_t fine = static_cast<std::size_t>(p.profile_bins) << p.profile_doublings;
    h.counts.assign(fine, 0.0);
    // The deck's weighted histograms (m, m v_a, m v_a^2) of the same heights.
    LammpsMoments mom;
    mom.mass.counts.assign(fine, 0.0);
    mom.momentum.assign(Dim, mom.mass);
    mom.moment2.assign(Dim, mom.mass);
    const std::int64_t n = p.measure_cycles * p.samples_per_cycle;
    for (std::int64_t k = 0; k <= n; ++k) {
        // The sampler's instants, to the bit.
        // The sampler's snapshot k (one per sample, none in the transient).
        ASSERT_EQ(engine.taken().size(), static_cast<std::size_t>(n + 1));
        const auto& s = engine.taken()[static_cast<std::size_t>(k)];
        EXPECT_EQ(s.time, sample_time(sp, static_cast<std::size_t>(k / 4),
                                      static_cast<std::size_t>(k % 4)));
        LammpsSample r;
        r.step = p.sample_step(k);
        r.com_height = com_height(s);
        r.kinetic_energy = kinetic_energy(s);
        r.potential_energy = potential_energy(s, 9.81);
        r.mean_square_speed = mean_square_speed(s);
        const auto rot = rotation_sample(s);
        r.relative_kinetic = rot.translational_temperature * Dim;
        const int drot = static_cast<int>(spin_components<Dim>);
        r.rotational = drot ? rot.rotational_temperature * drot : 0.0;
        r.mean_spin = rot.mean_spin;
        r.mean_square_spin = rot.mean_square_spin;
        r.max_height = -1.0;
        for (const auto& x : s.position) r.max_height = std::max(r.max_height, x.z());
        rows.push_back(r);
        if (k < n && (k % 4 == 0 || all_phases))
            for (std::size_t i = 0; i < s.size(); ++i) {
                const auto& x = s.position[i];
                const double bin = x.z() * static_cast<double>(fine) /
                                   std::ldexp(p.profile_initial_height, p.profile_doublings);
                if (x.z() < 0.0) {
                    h.missing += 1.0;
                    continue;
                }
                const auto b = static_cast<std::size_t>(bin);
                h.counts[b] += 1.0;
                mom.mass.counts[b] += s.mass[i];
                for (int a = 0; a < Dim; ++a) {
                    mom.momentum[a].counts[b] += s.mass[i] * s.velocity[i][a];
                    mom.moment2[a].counts[b] += s.mass[i] * s.velocity[i][a] * s.velocity[i][a];
                }
            }
    }
    h.outputs = 4;
    mom.mass.outputs = 4;
    for (int a = 0; a < Dim; ++a) mom.momentum[a].outputs = mom.moment2[a].outputs = 4;
    const Measurement b = lammps_measurement(p, rows, h, &mom);
    // Without the moments (a deck written before them) the profile has no temperatures.
    EXPECT_FALSE(lammps_measurement(p, rows, h).profile.has_velocities());
    EXPECT_EQ(b.samples, a.samples);
    EXPECT_EQ(b.com_height_phase0.mean, a.com_height_phase0.mean);
    EXPECT_EQ(b.com_height_phase0.error, a.com_height_phase0.error);
    EXPECT_EQ(b.com_height_mean.mean, a.com_height_mean.mean);
    EXPECT_EQ(b.com_height_mean.error, a.com_height_mean.error);
    EXPECT_EQ(b.kinetic_energy, a.kinetic_energy);
    EXPECT_EQ(b.potential_energy, a.potential_energy);
    EXPECT_EQ(b.mean_square_speed, a.mean_square_speed);
    EXPECT_DOUBLE_EQ(b.rotation.translational_temperature, a.rotation.translational_temperature);
    EXPECT_NEAR(b.rotation.rotational_energy, a.rotation.rotational_energy,
                1e-14 * a.rotation.rotational_energy);
    EXPECT_DOUBLE_EQ(b.rotation.rotational_temperature, a.rotation.rotational_temperature);
    EXPECT_DOUBLE_EQ(b.rotation.mean_spin, a.rotation.mean_spin);
    EXPECT_DOUBLE_EQ(b.rotation.mean_square_spin, a.rotation.mean_square_spin);
    EXPECT_EQ(b.measured_time, a.measured_time);
    ASSERT_EQ(b.cycles.size(), a.cycles.size());
    for (std::size_t c = 0; c < a.cycles.size(); ++c) {
        EXPECT_EQ(b.cycles[c].time, a.cycles[c].time);
        EXPECT_EQ(b.cycles[c].com_height, a.cycles[c].com_height);
        EXPECT_EQ(b.cycles[c].cycle_mean_height, a.cycles[c].cycle_mean_height);
        EXPECT_FALSE(b.cycles[c].collisions.has_value());
    }
    // The profile grew to the same range, with the same counts.
    ASSERT_EQ(b.profile.bins(), a.profile.bins());
    EXPECT_EQ(b.profile.max_height(), a.profile.max_height());
    EXPECT_GT(a.profile.max_height(), sp.profile_initial_height); // it did double
    EXPECT_EQ(b.profile.outside_fraction(), a.profile.outside_fraction());
    for (std::size_t k = 0; k < a.profile.bins(); ++k)
        EXPECT_EQ(b.profile.density(k), a.profile.density(k)) << k;
    if (all_phases) EXPECT_GT(a.profile.outside_fraction(), 0.0);
    // And the same temperatures, to rounding (the sums are taken in another order).
    int known = 0;
    for (std::size_t k = 0; k < a.profile.bins(); ++k)
        for (int ax = 0; ax < Dim; ++ax) {
            const auto ta = a.profile.temperature(k, ax), tb = b.profile.temperature(k, ax);
            ASSERT_EQ(ta.has_value(), tb.has_value()) << k << " " << ax;
            if (!ta) continue;
            EXPECT_NEAR(*tb, *ta, 1e-9 * *ta + 1e-300) << k << " " << ax;
            ++known;
        }
    EXPECT_GT(known, 0);
}

TEST(LammpsImport, MeasurementEqualsTheSamplersOnTheSameSnapshots2D) {
    import_matches_sampler<2>(false);
    import_matches_sampler<2>(true);
}
TEST(LammpsImport, MeasurementEqualsTheSamplersOnTheSameSnapshots3D) {
    import_matches_sampler<3>(false);
    import_matches_sampler<3>(true);
}

TEST(LammpsImport, RefusesAnUnfinishedRun) {
    LammpsPlan p;
    p.samples_per_cycle = 2;
    p.measure_cycles = 8;
    p.steps_per_sample = 5;
    p.first_sample_step = 100;
    std::vector<LammpsSample> rows(10);
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k].step = p.sample_step(static_cast<std::int64_t>(k));
    EXPECT_THROW((void)lammps_measurement(p, rows, {}), InputError);
}

TEST(LammpsImport, ReadsLammpsOutputFormats) {
    const auto rows = parse_lammps_samples(
        "# Time-averaged data for fix vb_samples\n"
        "# TimeStep c_vb_h c_vb_ke c_vb_pe c_vb_v2 c_vb_tr c_vb_rot[1] c_vb_rot[2] c_vb_rot[3] c_vb_hmax\n"
        "525168 0.020838542460373453 3.672447449467176e-05 4.2e-05 0.357 1.3e-06 0 -2.5 0 0.04097\n",
        "samples.txt");
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].step, 525168);
    EXPECT_EQ(rows[0].com_height, 0.020838542460373453);
    EXPECT_EQ(rows[0].mean_spin, -2.5);
    EXPECT_EQ(rows[0].max_height, 0.04097);
    const auto h = parse_lammps_histogram("# Histogrammed data for fix vb_profile\n"
                                          "# TimeStep Number-of-bins Total-counts Missing-counts Min-value Max-value\n"
                                          "# Bin Coord Count Count/Total\n"
                                          "100 3 6 1 -0.001 0.02\n1 0.005 2 0.4\n2 0.015 3 0.6\n3 0.025 0 0\n"
                                          "200 3 5 0 0.001 0.02\n1 0.005 1 0.2\n2 0.015 4 0.8\n3 0.025 0 0\n",
                                          3, "profile.histo");
    EXPECT_EQ(h.outputs, 2u);
    EXPECT_EQ(h.counts, (std::vector<double>{3, 7, 0}));
    EXPECT_EQ(h.missing, 1.0);
    EXPECT_THROW((void)parse_lammps_histogram("100 4 6 1 0 1\n", 3, "profile.histo"), InputError);
    const auto log = parse_lammps_log(
        "LAMMPS (29 Sep 2021 - Update 2)\n"
        "WARNING: No fixes with time integration, atoms won't move (src/verlet.cpp:55)\n"
        "Loop time of 0.0263922 on 2 procs for 6252 steps with 50 atoms\n"
        "Neighbor list builds = 0\nDangerous builds = 0\n"
        "Loop time of 1.41757 on 2 procs for 500160 steps with 50 atoms\n"
        "Neighbor list builds = 2685\nDangerous builds = 1\n"
        "WARNING: Something else (src/x.cpp:1)\nTotal wall time: 0:01:05\n");
    EXPECT_EQ(log.version, "LAMMPS (29 Sep 2021 - Update 2)");
    EXPECT_EQ(log.steps, 506412.0);
    EXPECT_EQ(log.ranks, 2.0);
    EXPECT_EQ(log.neighbour_list_builds, 2685.0);
    EXPECT_EQ(log.dangerous_builds, 1.0);
    EXPECT_EQ(log.wall_seconds, 65.0);
    EXPECT_EQ(log.warnings, (std::vector<std::string>{"LAMMPS: Something else"}));
}

TEST(LammpsRun, CommandIsSerialOrMpirun) {
    LammpsOptions o;
    EXPECT_EQ(lammps_command(o), (std::vector<std::string>{"lmp", "-in", "in.lammps", "-log",
                                                           "log.lammps", "-screen", "screen.txt",
                                                           "-nocite"}));
    o.ranks = 2;
    o.mpirun = "mpirun --oversubscribe";
    const auto c = lammps_command(o);
    ASSERT_GE(c.size(), 5u);
    EXPECT_EQ((std::vector<std::string>(c.begin(), c.begin() + 5)),
              (std::vector<std::string>{"mpirun", "--oversubscribe", "-np", "2", "lmp"}));
}

TEST(LammpsRun, MissingExecutableIsAnInputErrorNamingTheKey) {
    RunConfig c = paper({"engine=\"lammps\"", "lammps.executable=\"no-such-lammps-binary\""});
    const auto dir = std::filesystem::temp_directory_path() /
                     ("vibrobed_lammps_missing_" + std::to_string(::getpid()));
    try {
        (void)run_lammps(c, dir.string());
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key().value_or(""), "lammps.executable") << e.what();
    }
    // Checked before the deck is written: nothing is left behind.
    EXPECT_FALSE(std::filesystem::exists(dir));
    c.lammps.ranks = 2;
    c.lammps.mpirun = "no-such-mpi-launcher --oversubscribe";
    try {
        (void)run_lammps(c, dir.string());
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key().value_or(""), "lammps.mpirun") << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir));
    EXPECT_THROW(check_lammps_programs(c.lammps), InputError);
    c.lammps.mpirun = "sh"; // any program on PATH
    EXPECT_NO_THROW(check_lammps_programs(c.lammps));
    std::filesystem::remove_all(dir);
}

} // namespace
} // namespace vibrobed
