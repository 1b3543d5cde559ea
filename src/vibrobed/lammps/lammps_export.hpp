#pragma once
// A scenario's soft-sphere model as a LAMMPS input deck (docs/lammps.md): in.lammps, the
// initial state as a LAMMPS data file, and vibrobed-lammps.json, the manifest from which
// lammps_import.hpp turns the run's output into vibrobed's summary.
//
// Mapping (docs/lammps.md gives the derivations): the linear law is LAMMPS gran/hooke
// (gran/hooke/history with friction), Kn = K, gamma_n = 2 gamma (LAMMPS damps with m_eff
// gamma_n v_n, m_eff = m_red; vibrobed with gamma m_ij v_n, m_ij = 2 m_red), Kt = k_t,
// gamma_t(LAMMPS) = 2 gamma_t; walls and the plate are fix wall/gran with the wall's own
// K_w = m (omega^2 + gamma_w^2) and 2 gamma_w. Hertz is pair granular `hertz` with `damping
// tsuji` and `tangential mindlin`, its coefficients (4/3) E*, 8 G* and a Tsuji coefficient
// chosen so that LAMMPS's alpha equals vibrobed's (lammps_tsuji_coefficient). The plate's
// wiggle, lo + A (1 - cos(omega t')), is put in phase with z0(t) = A0 sin(omega t) by
// starting the deck a quarter period early with the plate at -A0 and the beads held still
// until the plate reaches z = 0 moving up, vibrobed's t = 0.
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/run_config.hpp"

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vibrobed {

/// What the deck asks LAMMPS to do, in steps; stored in the manifest for the import.
struct LammpsPlan {
    /// vibrobed's dimension (1, 2, 3) and LAMMPS's (2 for 1D and 2D, 3).
    int dim = 2;
    int lammps_dimension = 2;
    /// Time step dt [s]: vibrobed's MD step, or slightly shorter so that a quarter cycle is a
    /// whole number of steps (docs/lammps.md).
    double timestep = 0.0;
    /// Cycle period T [s] and samples per cycle S.
    double period = 0.0;
    std::int64_t samples_per_cycle = 1;
    /// Steps per sample interval T/S and per cycle.
    std::int64_t steps_per_sample = 0;
    std::int64_t steps_per_cycle = 0;
    /// LAMMPS's step number when the deck starts (reset_timestep); chosen so that the
    /// output fixes' sampling steps are multiples of their periods.
    std::int64_t start_step = 0;
    /// Steps the beads are held still while the plate rises from -A0 to 0 (a quarter cycle;
    /// 0 without a moving plate).
    std::int64_t hold_steps = 0;
    std::int64_t transient_cycles = 0;
    std::int64_t measure_cycles = 0;
    /// LAMMPS step of vibrobed's t = 0 and of the first sample (the end of the transient).
    std::int64_t zero_step = 0;
    std::int64_t first_sample_step = 0;
    /// The density profile: vibrobed's bins B (even) over [0, H0), doubled as needed; LAMMPS
    /// histograms B 2^K bins over [0, H0 2^K) and the import merges them.
    std::int64_t profile_bins = 0;
    double profile_initial_height = 0.0;
    int profile_doublings = 0;
    bool profile_all_phases = false;
    /// Measured cycles per histogram output (a divisor of measure_cycles keeping the counts
    /// of one output below 10^6, which LAMMPS prints exactly).
    std::int64_t profile_cycles_per_output = 1;
    /// The deck also writes the profile's mass and velocity moments per fine bin
    /// (lammps_moment_files), from which the import builds the temperature profile; false in
    /// manifests of decks written before it did.
    bool profile_moments = false;
    /// Beads N, the gravity g [m/s^2], the inertia factor q.
    std::int64_t beads = 0;
    double gravity = 0.0;
    double inertia_factor = 0.4;
    /// LAMMPS x, y = vibrobed x, y - horizontal_offset [m] (the cylinder's axis at LAMMPS's
    /// origin; 0 otherwise).
    double horizontal_offset = 0.0;
    /// Trajectory frames every this many measured cycles (0 = none), as frames.dump.
    std::int64_t frame_interval = 0;
    /// t_MD / t_c,min of the LAMMPS step (dimensionless).
    double timestep_over_contact_time = 0.0;

    /// LAMMPS step of sample k (k = 0 .. measure_cycles S) of the measurement.
    [[nodiscard]] std::int64_t sample_step(std::int64_t k) const {
        return first_sample_step + k * steps_per_sample;
    }
};

void to_json(nlohmann::json& j, const LammpsPlan& p);
void from_json(const nlohmann::json& j, LammpsPlan& p);

/// The files of an exported run.
struct LammpsDeck {
    std::string input;          ///< in.lammps
    std::string data;           ///< initial.data (LAMMPS data file, atom_style sphere)
    nlohmann::json manifest;    ///< vibrobed-lammps.json
    LammpsPlan plan;
    /// A scenario that starts from a state CSV: that file and its digest (FNV-1a 64). The
    /// export keeps a copy (initial_state.csv), so that the import needs only the directory.
    std::string initial_state_path;
    std::string initial_state_digest;
};

/// File names inside an export directory.
inline constexpr const char* lammps_input_file = "in.lammps";
inline constexpr const char* lammps_data_file = "initial.data";
inline constexpr const char* lammps_manifest_file = "vibrobed-lammps.json";
/// The copy of the scenario's state CSV (particles.initial), when it starts from one.
inline constexpr const char* lammps_state_file = "initial_state.csv";
/// Written by the LAMMPS run.
inline constexpr const char* lammps_samples_file = "samples.txt";
inline constexpr const char* lammps_profile_file = "profile.histo";
inline constexpr const char* lammps_final_file = "final.dump";
inline constexpr const char* lammps_frames_file = "frames.dump";
inline constexpr const char* lammps_log_file = "log.lammps";
/// The profile's moments (fix ave/histo/weight outputs, weights m, m v_a and m v_a^2 of
/// each of vibrobed's dim axes a), in the order mass, then momentum and second moment of
/// axis 0, 1, ...: "profile_m.histo", "profile_m_vx.histo", "profile_m_vx2.histo", ...
/// (LAMMPS's velocity component names: vibrobed's 1D column is LAMMPS's y).
[[nodiscard]] std::vector<std::string> lammps_moment_files(int dim);

/// What LAMMPS cannot express in this configuration, each an InputError naming the key,
/// the value and the reason; empty when it can be exported. The configuration must be
/// valid (Scenario::validate) with engine "md" or "lammps".
[[nodiscard]] std::vector<InputError> lammps_problems(const RunConfig& config);

/// Throws the first of lammps_problems (engine "ed" included: key engine).
void check_lammps_export(const RunConfig& config);

/// The deck of a configuration (engine "md" or "lammps"; the deck is the same). Throws
/// InputError for what LAMMPS cannot express.
[[nodiscard]] LammpsDeck make_lammps_deck(const RunConfig& config);

/// Writes the deck's files into dir (created if needed; existing files of these names are
/// replaced).
void write_lammps_deck(const LammpsDeck& deck, const std::string& dir);

/// LAMMPS's Tsuji damping (pair granular `damping tsuji`, 29 Sep 2021 and later) takes a
/// coefficient e and damps with alpha(e) = 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 +
/// 27.467 e^4 - 18.022 e^5 + 4.8218 e^6 (dimensionless), the same force law as vibrobed's
/// HertzTsuji. This alpha is not the one whose restitution is e (LAMMPS's e = 0.92 gives a
/// restitution of 0.943; docs/lammps.md), so the export passes the e whose alpha is
/// vibrobed's calibrated alpha.
[[nodiscard]] double lammps_tsuji_alpha(double coefficient);
/// The coefficient e with lammps_tsuji_alpha(e) = alpha (alpha > 0; alpha is decreasing in
/// e, which may fall outside [0, 1]); lammps_tsuji_alpha of the result is alpha to 1e-14
/// (the polynomial's own rounding: its terms reach 27).
[[nodiscard]] double lammps_tsuji_coefficient(double alpha);

} // namespace vibrobed
