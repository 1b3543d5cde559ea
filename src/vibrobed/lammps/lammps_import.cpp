#include "vibrobed/lammps/lammps_import.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/vec.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/state_csv.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/io/writers.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <optional>
#include <fstream>
#include <limits>
#include <set>
#include <variant>
#include <sstream>

namespace vibrobed {
namespace fs = std::filesystem;
namespace {

std::string slurp(const fs::path& p, bool required = true) {
    std::ifstream in(p, std::ios::binary);
    if (!in) {
        if (!required) return {};
        throw InputError(fmt::format("{}: missing or unreadable (has the LAMMPS run of this "
                                     "export finished? see {})",
                                     p.string(), lammps_log_file));
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Whitespace-separated fields of a line.
std::vector<std::string_view> fields(std::string_view line) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        const std::size_t b = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > b) out.push_back(line.substr(b, i - b));
    }
    return out;
}

std::vector<std::string_view> lines(std::string_view text) {
    std::vector<std::string_view> out;
    std::size_t b = 0;
    while (b < text.size()) {
        const std::size_t e = text.find('\n', b);
        const std::size_t end = e == std::string_view::npos ? text.size() : e;
        out.push_back(text.substr(b, end - b));
        b = end + 1;
    }
    return out;
}

bool to_double(std::string_view s, double& out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}
bool to_int(std::string_view s, std::int64_t& out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

/// The resolved scenario (one level of tables) as TOML text, which parse_scenario reads
/// back into the same configuration.
std::string toml_value(const nlohmann::json& v) {
    if (v.is_string()) {
        std::string s = "\"";
        for (const char ch : v.get<std::string>()) {
            if (ch == '"' || ch == '\\') s += '\\';
            s += ch;
        }
        return s + "\"";
    }
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_integer()) return v.dump();
    if (v.is_number()) {
        const double d = v.get<double>();
        std::string s = fmt::format("{}", d);
        return s;
    }
    throw InputError(fmt::format("{}: scenario value {} cannot be written as TOML",
                                 lammps_manifest_file, v.dump()));
}

std::string scenario_toml(const nlohmann::json& scenario) {
    std::string top, tables;
    for (const auto& [k, v] : scenario.items()) {
        if (v.is_object()) {
            tables += fmt::format("\n[{}]\n", k);
            for (const auto& [k2, v2] : v.items()) tables += fmt::format("{} = {}\n", k2, toml_value(v2));
        } else {
            top += fmt::format("{} = {}\n", k, toml_value(v));
        }
    }
    return top + tables;
}

/// Spin components of vibrobed's dimension: 0 in 1D, 1 in 2D, 3 in 3D.
int rotational_dof(int dim) { return dim == 3 ? 3 : dim == 2 ? 1 : 0; }

/// Appends one bead of a dump row (id x y z vx vy vz omegax omegay omegaz radius; v[11] the
/// mass) to snap, in vibrobed's axes (2D: LAMMPS's x-y plane is vibrobed's x-z; 3D: shifted
/// back by the deck's horizontal offset).
template <int Dim>
void add_dump_bead(Snapshot<Dim>& snap, const double* v, const LammpsPlan& plan) {
    const double off = plan.horizontal_offset;
    Vec<Dim> r{}, u{};
    Spin<Dim> w{};
    if constexpr (Dim == 1) {
        r[0] = v[2];
        u[0] = v[5];
    } else if constexpr (Dim == 2) {
        r = Vec<2>{{v[1], v[2]}};
        u = Vec<2>{{v[4], v[5]}};
        w[0] = v[9];
    } else {
        r = Vec<3>{{v[1] + off, v[2] + off, v[3]}};
        u = Vec<3>{{v[4], v[5], v[6]}};
        w = {v[7], v[8], v[9]};
    }
    snap.position.push_back(r);
    snap.velocity.push_back(u);
    if constexpr (Dim >= 2) {
        snap.spin.push_back(w);
        snap.inertia.push_back(plan.inertia_factor * v[11] * v[10] * v[10]);
    }
    snap.diameter.push_back(2.0 * v[10]);
    snap.mass.push_back(v[11]);
}

/// Completes a snapshot read from a dump: the time [s] of its step, the plate there, and
/// positions along periodic axes wrapped into [0, period), as vibrobed's engines give them
/// (LAMMPS moves an atom back into the box only when it rebuilds its neighbour lists, so a
/// dump may hold atoms up to half the skin outside).
template <int Dim>
void finish_dump_snapshot(Snapshot<Dim>& snap, std::int64_t step, const LammpsPlan& plan,
                          const Scenario& s) {
    const PeriodicDomain<Dim> domain = periodic_domain<Dim>(s.box);
    if (domain.any_periodic())
        for (auto& r : snap.position) r = domain.wrap(r);
    snap.time = static_cast<double>(step - plan.zero_step) * plan.timestep;
    if (s.box.has_plate()) {
        snap.plate_position = s.drive.position(snap.time);
        snap.plate_velocity = s.drive.velocity(snap.time);
    }
}

template <int Dim>
Snapshot<Dim> final_snapshot(std::string_view text, const LammpsPlan& plan, const Scenario& s,
                             const std::string& name) {
    Snapshot<Dim> snap;
    const auto ls = lines(text);
    std::size_t i = 0;
    std::int64_t step = 0, atoms = -1;
    std::vector<std::string_view> columns;
    for (; i < ls.size(); ++i) {
        const auto l = ls[i];
        if (l.rfind("ITEM: TIMESTEP", 0) == 0 && i + 1 < ls.size()) {
            (void)to_int(fields(ls[i + 1]).empty() ? "" : fields(ls[i + 1])[0], step);
        } else if (l.rfind("ITEM: NUMBER OF ATOMS", 0) == 0 && i + 1 < ls.size()) {
            (void)to_int(fields(ls[i + 1]).empty() ? "" : fields(ls[i + 1])[0], atoms);
        } else if (l.rfind("ITEM: ATOMS", 0) == 0) {
            columns = fields(l.substr(11));
            ++i;
            break;
        }
    }
    const std::vector<std::string_view> want = {"id", "x", "y", "z", "vx", "vy", "vz",
                                                "omegax", "omegay", "omegaz", "radius", "mass"};
    if (columns != want || atoms != plan.beads)
        throw InputError(fmt::format("{}: not the final dump the deck writes ({} beads with "
                                     "columns id x y z vx vy vz omegax omegay omegaz radius mass)",
                                     name, plan.beads));
    for (; i < ls.size(); ++i) {
        const auto f = fields(ls[i]);
        if (f.empty()) continue;
        double v[12];
        bool ok = f.size() == 12;
        for (std::size_t k = 0; ok && k < 12; ++k) ok = to_double(f[k], v[k]);
        if (!ok) throw InputError(fmt::format("{}: line {} is not 12 numbers", name, i + 1));
        add_dump_bead(snap, v, plan);
    }
    if (static_cast<std::int64_t>(snap.size()) != plan.beads)
        throw InputError(fmt::format("{}: {} beads, the deck has {}", name, snap.size(), plan.beads));
    finish_dump_snapshot(snap, step, plan, s);
    return snap;
}

/// The frames of frames.dump (the deck's dump vb_frames: id x y z vx vy vz omegax omegay
/// omegaz radius, sorted by id) as snapshots with the final state's masses, each with its
/// measured cycle k = (step - first sample step) / steps per cycle.
template <int Dim>
std::vector<std::pair<std::size_t, AnySnapshot>>
frame_snapshots(std::string_view text, const LammpsPlan& plan, const Scenario& s,
                const Snapshot<Dim>& final_state, const std::string& name) {
    std::vector<std::pair<std::size_t, AnySnapshot>> out;
    const auto ls = lines(text);
    const std::vector<std::string_view> want = {"id", "x", "y", "z", "vx", "vy", "vz",
                                                "omegax", "omegay", "omegaz", "radius"};
    std::int64_t step = -1, atoms = -1;
    for (std::size_t i = 0; i < ls.size(); ++i) {
        const auto l = ls[i];
        if (l.rfind("ITEM: TIMESTEP", 0) == 0 && i + 1 < ls.size()) {
            const auto f = fields(ls[i + 1]);
            if (f.empty() || !to_int(f[0], step))
                throw InputError(fmt::format("{}: line {}: no time step", name, i + 2));
        } else if (l.rfind("ITEM: NUMBER OF ATOMS", 0) == 0 && i + 1 < ls.size()) {
            const auto f = fields(ls[i + 1]);
            if (f.empty() || !to_int(f[0], atoms))
                throw InputError(fmt::format("{}: line {}: no atom count", name, i + 2));
        } else if (l.rfind("ITEM: ATOMS", 0) == 0) {
            if (fields(l.substr(11)) != want || atoms != plan.beads || step < plan.first_sample_step ||
                (step - plan.first_sample_step) % plan.steps_per_cycle != 0)
                throw InputError(fmt::format("{}: line {}: not a frame the deck writes ({} beads "
                                             "with columns id x y z vx vy vz omegax omegay "
                                             "omegaz radius, at phase zero)",
                                             name, i + 1, plan.beads));
            Snapshot<Dim> snap;
            for (std::int64_t b = 0; b < atoms; ++b) {
                if (++i >= ls.size())
                    throw InputError(fmt::format("{}: the frame at step {} is cut short", name, step));
                const auto f = fields(ls[i]);
                double v[12];
                bool ok = f.size() == 11;
                for (std::size_t k = 0; ok && k < 11; ++k) ok = to_double(f[k], v[k]);
                if (!ok) throw InputError(fmt::format("{}: line {} is not 11 numbers", name, i + 1));
                v[11] = final_state.mass[static_cast<std::size_t>(b)];
                add_dump_bead(snap, v, plan);
            }
            finish_dump_snapshot(snap, step, plan, s);
            out.emplace_back(static_cast<std::size_t>((step - plan.first_sample_step) /
                                                      plan.steps_per_cycle),
                             AnySnapshot{std::move(snap)});
        }
    }
    return out;
}

} // namespace

std::vector<LammpsSample> parse_lammps_samples(std::string_view text, const std::string& name,
                                               std::int64_t first_step) {
    std::vector<LammpsSample> out;
    const auto ls = lines(text);
    for (std::size_t i = 0; i < ls.size(); ++i) {
        const auto f = fields(ls[i]);
        if (f.empty() || f[0].front() == '#') continue;
        LammpsSample r;
        double v[9];
        bool ok = f.size() == 10 && to_int(f[0], r.step);
        for (std::size_t k = 0; ok && k < 9; ++k) ok = to_double(f[k + 1], v[k]);
        if (!ok)
            throw InputError(fmt::format("{}: line {} is not a step and 9 numbers", name, i + 1));
        r.com_height = v[0];
        r.kinetic_energy = v[1];
        r.potential_energy = v[2];
        r.mean_square_speed = v[3];
        r.relative_kinetic = v[4];
        r.rotational = v[5];
        r.mean_spin = v[6];
        r.mean_square_spin = v[7];
        r.max_height = v[8];
        if (r.step >= first_step) out.push_back(r);
    }
    return out;
}

LammpsHistogram parse_lammps_histogram(std::string_view text, std::size_t bins,
                                       const std::string& name, std::int64_t first_step) {
    LammpsHistogram h;
    h.counts.assign(bins, 0.0);
    const auto ls = lines(text);
    std::size_t i = 0;
    auto bad = [&](const std::string& what) {
        return InputError(fmt::format("{}: line {}: {}", name, i + 1, what));
    };
    while (i < ls.size()) {
        const auto f = fields(ls[i]);
        if (f.empty() || f[0].front() == '#') {
            ++i;
            continue;
        }
        // Header of one output: step, bins, total, missing, min, max.
        std::int64_t step = 0, n = 0;
        double total = 0.0, missing = 0.0;
        if (f.size() != 6 || !to_int(f[0], step) || !to_int(f[1], n) || !to_double(f[2], total) ||
            !to_double(f[3], missing))
            throw bad("expected an output header (step, bins, total, missing, min, max)");
        if (n != static_cast<std::int64_t>(bins))
            throw bad(fmt::format("{} bins, the deck asked for {}", n, bins));
        ++i;
        const bool measured = step >= first_step;
        for (std::size_t b = 0; b < bins; ++b, ++i) {
            if (i >= ls.size()) throw bad("the output ends early");
            const auto g = fields(ls[i]);
            std::int64_t index = 0;
            double coord = 0.0, count = 0.0;
            if (g.size() != 4 || !to_int(g[0], index) || !to_double(g[1], coord) ||
                !to_double(g[2], count) || index != static_cast<std::int64_t>(b) + 1)
                throw bad(fmt::format("expected bin {}", b + 1));
            if (measured) h.counts[b] += count;
        }
        if (!measured) continue;
        h.total += total;
        h.missing += missing;
        ++h.outputs;
    }
    return h;
}

Measurement lammps_measurement(const LammpsPlan& plan, const std::vector<LammpsSample>& rows,
                               const LammpsHistogram& histogram, const LammpsMoments* moments) {
    const std::int64_t S = plan.samples_per_cycle;
    const std::int64_t M = plan.measure_cycles;
    const std::int64_t n_samples = M * S;
    if (static_cast<std::int64_t>(rows.size()) != n_samples + 1)
        throw InputError(fmt::format("{}: {} samples, the deck asks for {} (is the LAMMPS run "
                                     "complete? see {})",
                                     lammps_samples_file, rows.size(), n_samples + 1,
                                     lammps_log_file));
    for (std::int64_t k = 0; k <= n_samples; ++k)
        if (rows[static_cast<std::size_t>(k)].step != plan.sample_step(k))
            throw InputError(fmt::format("{}: sample {} is at step {}, the deck's is {}",
                                         lammps_samples_file, k,
                                         rows[static_cast<std::size_t>(k)].step,
                                         plan.sample_step(k)));
    const double T = plan.period;
    const double N = static_cast<double>(plan.beads);
    const int D = plan.dim;
    const int D_rot = rotational_dof(D);
    Measurement m;
    // The sampler's instants to the bit (sample_time, one rounding).
    SamplingPlan timing;
    timing.period = T;
    timing.transient_cycles = static_cast<std::size_t>(plan.transient_cycles);
    timing.samples_per_cycle = static_cast<std::size_t>(S);
    std::vector<double> h0_series, hmean_series;
    double sum_ek = 0.0, sum_ep = 0.0, sum_v2 = 0.0;
    RotationSample sum_rot;
    CycleRecord rec;
    double cycle_sum = 0.0;
    double profile_max = -std::numeric_limits<double>::infinity();
    std::int64_t profile_samples = 0;
    // The sampler's loop (observe/sampler.hpp), with LAMMPS's reductions for the snapshots.
    for (std::int64_t k = 0; k <= n_samples; ++k) {
        const LammpsSample& r = rows[static_cast<std::size_t>(k)];
        const std::int64_t cycle = k / S;
        const std::int64_t j = k % S;
        const double t = sample_time(timing, static_cast<std::size_t>(cycle),
                                     static_cast<std::size_t>(j));
        if (j == 0) {
            if (k > 0) {
                rec.cycle_mean_height = cycle_sum / static_cast<double>(S);
                hmean_series.push_back(rec.cycle_mean_height);
                m.cycles.push_back(rec);
            }
            if (k == n_samples) break;
            rec = CycleRecord{};
            rec.cycle = static_cast<std::size_t>(cycle);
            rec.time = t;
            rec.com_height = r.com_height;
            rec.kinetic_energy = r.kinetic_energy;
            rec.potential_energy = r.potential_energy;
            rec.collisions = std::nullopt;
            rec.max_overlap = std::nullopt;
            cycle_sum = 0.0;
            h0_series.push_back(r.com_height);
        }
        cycle_sum += r.com_height;
        if (j == 0 || plan.profile_all_phases) {
            profile_max = std::max(profile_max, r.max_height);
            ++profile_samples;
        }
        sum_ek += r.kinetic_energy;
        sum_ep += r.potential_energy;
        sum_v2 += r.mean_square_speed;
        sum_rot.translational_temperature += r.relative_kinetic / D;
        if (D_rot > 0) {
            sum_rot.rotational_energy += 0.5 * N * r.rotational;
            sum_rot.rotational_temperature += r.rotational / D_rot;
            sum_rot.mean_spin += r.mean_spin;
            sum_rot.mean_square_spin += r.mean_square_spin;
        }
        ++m.samples;
    }
    const double ns = m.samples ? static_cast<double>(m.samples) : 1.0;
    m.kinetic_energy = sum_ek / ns;
    m.potential_energy = sum_ep / ns;
    m.elastic_energy = 0.0; // unknown: LAMMPS's granular styles report no contact energy
    m.mean_square_speed = sum_v2 / ns;
    m.rotation = {sum_rot.rotational_energy / ns, sum_rot.translational_temperature / ns,
                  sum_rot.rotational_temperature / ns, sum_rot.mean_spin / ns,
                  sum_rot.mean_square_spin / ns};
    m.com_height_phase0 = block_average(h0_series);
    m.com_height_mean = block_average(hmean_series);
    m.measured_time = static_cast<double>(M) * T;

    // The profile: the sampler's histogram doubles its range H0 until every height seen is
    // below it; LAMMPS's fine bins (B 2^K over H0 2^K) merge 2^d at a time into that range.
    const auto B = static_cast<std::size_t>(plan.profile_bins);
    const int K = plan.profile_doublings;
    if (histogram.counts.size() != (B << K))
        throw InputError(fmt::format("{}: {} bins, the deck asks for {}", lammps_profile_file,
                                     histogram.counts.size(), B << K));
    int d = 0;
    while (d <= K && !(profile_max < std::ldexp(plan.profile_initial_height, d))) ++d;
    if (d > K)
        throw SimulationError(fmt::format(
            "a bead rose to {:.4g} m, above the {:.4g} m that the exported LAMMPS histogram "
            "covers (docs/lammps.md); the profile cannot be rebuilt",
            profile_max, std::ldexp(plan.profile_initial_height, K)));
    const double expected = N * static_cast<double>(profile_samples);
    double in_range = 0.0;
    for (double c : histogram.counts) in_range += c;
    if (histogram.outputs * static_cast<std::size_t>(plan.profile_cycles_per_output) !=
            static_cast<std::size_t>(M) ||
        in_range + histogram.missing != expected)
        throw InputError(fmt::format("{}: {} outputs holding {} heights, the deck asks for {} "
                                     "outputs of {} heights in all",
                                     lammps_profile_file, histogram.outputs,
                                     in_range + histogram.missing,
                                     M / plan.profile_cycles_per_output, expected));
    std::vector<double> counts(B, 0.0);
    const std::size_t group = std::size_t{1} << d;
    for (std::size_t i = 0; i < histogram.counts.size(); ++i)
        counts[std::min(i / group, B - 1)] += histogram.counts[i];
    const double range = std::ldexp(plan.profile_initial_height, d);
    if (!moments) {
        m.profile = DensityProfile::from_counts(std::move(counts), range, expected,
                                                histogram.missing);
        return m;
    }
    // The moments merge into the same bins.
    const auto dim = static_cast<std::size_t>(plan.dim);
    if (moments->momentum.size() != dim || moments->moment2.size() != dim)
        throw InputError(fmt::format("LAMMPS profile moments: {} and {} axes for a {}D bed",
                                     moments->momentum.size(), moments->moment2.size(), dim));
    constexpr std::size_t A = DensityProfile::kAxes;
    std::vector<double> mass(B, 0.0), momentum(A * B, 0.0), moment2(A * B, 0.0);
    const auto merge = [&](const LammpsHistogram& h, std::vector<double>& into, std::size_t stride,
                           std::size_t axis) {
        if (h.counts.size() != histogram.counts.size() || h.outputs != histogram.outputs)
            throw InputError(fmt::format("LAMMPS profile moments: {} bins in {} outputs, the "
                                         "profile has {} in {}",
                                         h.counts.size(), h.outputs, histogram.counts.size(),
                                         histogram.outputs));
        for (std::size_t i = 0; i < h.counts.size(); ++i)
            into[stride * std::min(i / group, B - 1) + axis] += h.counts[i];
    };
    merge(moments->mass, mass, 1, 0);
    for (std::size_t a = 0; a < dim; ++a) {
        merge(moments->momentum[a], momentum, A, a);
        merge(moments->moment2[a], moment2, A, a);
    }
    // LAMMPS prints 6 significant digits: a second moment can come out a little negative
    // where it is about zero, or a mass where there is none; such bins carry no temperature.
    for (std::size_t k = 0; k < B; ++k) {
        const bool empty = !(counts[k] > 0.0);
        if (empty || mass[k] < 0.0) mass[k] = 0.0;
        for (std::size_t a = 0; a < A; ++a)
            if (empty || moment2[A * k + a] < 0.0) moment2[A * k + a] = 0.0;
    }
    m.profile = DensityProfile::from_moments(std::move(counts), std::move(mass),
                                             std::move(momentum), std::move(moment2), plan.dim,
                                             range, expected, histogram.missing);
    return m;
}

LammpsLog parse_lammps_log(std::string_view text) {
    LammpsLog out;
    std::set<std::string> seen;
    for (const auto l : lines(text)) {
        const auto f = fields(l);
        if (f.empty()) continue;
        if (out.version.empty() && l.rfind("LAMMPS (", 0) == 0) out.version = std::string(l);
        if (f.size() >= 9 && f[0] == "Loop" && f[1] == "time") {
            // Loop time of T on P procs for N steps with A atoms
            double steps = 0.0, procs = 0.0;
            if (to_double(f[5], procs) && to_double(f[8], steps)) {
                out.steps += steps;
                out.ranks = procs;
            }
        }
        if (f.size() >= 5 && f[0] == "Neighbor" && f[1] == "list" && f[2] == "builds") {
            double v = 0.0;
            if (to_double(f[4], v)) out.neighbour_list_builds += v;
        }
        if (f.size() >= 4 && f[0] == "Dangerous" && f[1] == "builds") {
            double v = 0.0;
            if (to_double(f[3], v)) out.dangerous_builds += v;
        }
        if (f.size() >= 4 && f[0] == "Total" && f[1] == "wall" && f[2] == "time:") {
            // h:mm:ss
            int h = 0, mnt = 0, s = 0;
            if (std::sscanf(std::string(f[3]).c_str(), "%d:%d:%d", &h, &mnt, &s) == 3)
                out.wall_seconds = 3600.0 * h + 60.0 * mnt + s;
        }
        if (l.rfind("WARNING: ", 0) == 0) {
            std::string w(l.substr(9));
            // The deck's own quarter cycle without an integrator.
            if (w.rfind("No fixes with time integration", 0) == 0) continue;
            if (const auto paren = w.find(" (src/"); paren != std::string::npos) w.resize(paren);
            if (seen.insert(w).second) out.warnings.push_back("LAMMPS: " + w);
        }
    }
    return out;
}

LammpsImport import_lammps(const std::string& dir) {
    const fs::path d(dir);
    LammpsImport run;
    nlohmann::json manifest;
    try {
        manifest = nlohmann::json::parse(slurp(d / lammps_manifest_file));
    } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("{}: not valid JSON ({})", (d / lammps_manifest_file).string(),
                                     e.what()));
    }
    if (!manifest.is_object() || manifest.value("format", 0) != 1 || !manifest.contains("plan") ||
        !manifest.contains("scenario") || !manifest.contains("derived"))
        throw InputError(fmt::format("{}: not a vibrobed LAMMPS export (format 1)",
                                     (d / lammps_manifest_file).string()));
    run.plan = manifest.at("plan").get<LammpsPlan>();
    run.scenario = manifest.at("scenario");
    // A state CSV start is read from the export's copy (the original may have moved).
    std::shared_ptr<const StateFile> state;
    if (manifest.contains("initial_state"))
        state = std::make_shared<const StateFile>(
            read_state_csv((d / lammps_state_file).string(), run.scenario.value("dimension", 2)));
    run.config = parse_scenario(scenario_toml(run.scenario), dir, {}, state);
    const LammpsPlan& p = run.plan;

    const auto samples =
        parse_lammps_samples(slurp(d / lammps_samples_file), (d / lammps_samples_file).string(),
                             p.first_sample_step);
    const auto histogram =
        parse_lammps_histogram(slurp(d / lammps_profile_file),
                               static_cast<std::size_t>(p.profile_bins) << p.profile_doublings,
                               (d / lammps_profile_file).string(), p.first_sample_step);
    run.log = parse_lammps_log(slurp(d / lammps_log_file, false));

    // The temperature profile's moments, when the deck wrote them.
    std::optional<LammpsMoments> moments;
    if (p.profile_moments) {
        const auto files = lammps_moment_files(p.dim);
        auto read = [&](std::size_t k) {
            return parse_lammps_histogram(slurp(d / files[k]),
                                          static_cast<std::size_t>(p.profile_bins)
                                              << p.profile_doublings,
                                          (d / files[k]).string(), p.first_sample_step);
        };
        moments.emplace();
        moments->mass = read(0);
        for (std::size_t a = 0; a < static_cast<std::size_t>(p.dim); ++a) {
            moments->momentum.push_back(read(1 + 2 * a));
            moments->moment2.push_back(read(2 + 2 * a));
        }
    }

    RunResult& r = run.result;
    r.measurement = lammps_measurement(p, samples, histogram, moments ? &*moments : nullptr);
    const std::string final_text = slurp(d / lammps_final_file);
    const std::string final_name = (d / lammps_final_file).string();
    switch (p.dim) {
    case 1: r.final_state = final_snapshot<1>(final_text, p, run.config.scenario, final_name); break;
    case 2: r.final_state = final_snapshot<2>(final_text, p, run.config.scenario, final_name); break;
    case 3: r.final_state = final_snapshot<3>(final_text, p, run.config.scenario, final_name); break;
    default:
        throw InputError(fmt::format("{}: plan.dim = {}: must be 1, 2 or 3", lammps_manifest_file,
                                     p.dim));
    }
    if (run.config.output.snapshot_interval > 0) {
        // The frames, for the trajectory the scenario asks for (written with the results).
        const std::string frames_name = (d / lammps_frames_file).string();
        const std::string frames_text = slurp(d / lammps_frames_file);
        std::visit(
            [&]<int D>(const Snapshot<D>& fin) {
                run.frames = frame_snapshots<D>(frames_text, p, run.config.scenario, fin, frames_name);
            },
            r.final_state);
    }
    r.stats.extra = {{"lammps_steps", run.log.steps},
                     {"neighbour_list_builds", run.log.neighbour_list_builds},
                     {"dangerous_builds", run.log.dangerous_builds},
                     {"mpi_ranks", run.log.ranks}};
    r.derived = manifest.at("derived").get<DerivedParameters>();
    r.observables = observables_of(run.config, r.measurement, r.stats,
                                   static_cast<std::size_t>(p.beads));
    // Not reported by LAMMPS (docs/lammps.md): collisions (hence t_ev and sigma), the
    // largest penetration, the contact energy.
    Observables& o = r.observables;
    o.collisions = std::nullopt;
    o.t_ev = std::nullopt;
    o.sigma = std::nullopt;
    o.max_overlap = std::nullopt;
    o.max_overlap_over_d = std::nullopt;
    o.elastic_energy = std::nullopt;
    r.diagnostics.engine = EngineKind::lammps;
    r.diagnostics.counters = r.stats.extra;
    r.diagnostics.collisions_total_run = std::nullopt;
    r.diagnostics.transient_max_overlap = std::nullopt;
    r.diagnostics.profile_outside_fraction = r.measurement.profile.outside_fraction();
    if (p.timestep_over_contact_time > 1.0 / 40.0)
        r.warnings.push_back(fmt::format(
            "time step {:.3g} s exceeds t_c/40 = {:.3g} s (the paper's bound)", p.timestep,
            p.timestep / p.timestep_over_contact_time / 40.0));
    for (const auto& w : run.log.warnings) r.warnings.push_back(w);
    r.wall_seconds = run.log.wall_seconds;
    return run;
}

Summary lammps_summary(const LammpsImport& run) {
    Summary s = make_summary(run.config, run.result);
    s.engine = EngineKind::lammps;
    s.scenario = run.scenario;
    return s;
}

void write_lammps_results(const LammpsImport& run, const std::string& out_dir) {
    const fs::path d(out_dir);
    write_file_atomic((d / "profile.csv").string(), profile_csv(run.result.measurement, run.scenario));
    if (run.config.output.timeseries)
        write_file_atomic((d / "timeseries.csv").string(),
                          timeseries_csv(run.result.measurement, run.scenario));
    if (run.config.output.snapshot_interval > 0) {
        // The frames as `vibrobed run` writes them (output.trajectory: xyz, h5md or vtk).
        AnyTrajectoryWriter trajectory(run.config.output.trajectory, out_dir,
                                       trajectory_info(run.config));
        for (const auto& [cycle, frame] : run.frames) trajectory.write(frame, cycle);
        trajectory.commit();
    }
    // final.csv as `vibrobed run` writes it (the state CSV, in the run's dimension).
    write_file_atomic((d / "final.csv").string(),
                      std::visit([&](const auto& s) { return final_state_csv(s, run.scenario); },
                                 run.result.final_state));
    write_file_atomic((d / "summary.json").string(),
                      summary_to_json(lammps_summary(run)).dump(2) + "\n");
}

} // namespace vibrobed
