#include "lammps_commands.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/lammps/lammps_export.hpp"
#include "vibrobed/lammps/lammps_import.hpp"
#include "vibrobed/lammps/lammps_run.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <memory>

namespace vibrobed {
namespace {
namespace fs = std::filesystem;

struct ExportArgs {
    std::string scenario;
    std::string out_dir;
    std::vector<std::string> sets;
};

struct ImportArgs {
    std::string dir;
    std::string out_dir;
};

std::string error_text(const std::optional<double>& e) {
    return e ? fmt::format("{:.1e}", *e) : std::string("n/a");
}

void print_result(const LammpsImport& run, const std::string& out_dir) {
    for (const auto& w : run.result.warnings) std::cerr << "warning: " << w << '\n';
    const Observables& o = run.result.observables;
    std::cout << fmt::format("h_cm - h_cm0 = {:.4e} +- {} m  (h_cm = {:.4e} m at phase zero, "
                             "h_cm0 = {:.4e} m)\n",
                             o.delta_h, error_text(o.delta_h_error), o.h_cm_phase0, o.h_cm0);
    std::cout << fmt::format("A0 omega = {:.4g} m/s, alpha = {:.4g}, X = {:.4g} (LAMMPS, {} "
                             "rank{}, {} steps, {:.1f} s)\n",
                             o.A0_omega, o.alpha, o.X, run.log.ranks, run.log.ranks == 1 ? "" : "s",
                             run.log.steps, run.result.wall_seconds);
    std::cout << "results in " << out_dir << '\n';
}

int cmd_export(const ExportArgs& a) {
    RunConfig c = load_scenario_file(a.scenario, a.sets);
    check_lammps_export(c);
    const LammpsDeck deck = make_lammps_deck(c);
    const auto claim = claim_new_directory(a.out_dir);
    write_lammps_deck(deck, a.out_dir);
    const LammpsPlan& p = deck.plan;
    std::cout << fmt::format("{}/{}: {} beads ({}D), {} steps of {:.6g} s ({} per cycle), "
                             "{} + {} cycles\n",
                             a.out_dir, lammps_input_file, p.beads, p.dim,
                             p.zero_step - p.start_step +
                                 (p.transient_cycles + p.measure_cycles) * p.steps_per_cycle,
                             p.timestep, p.steps_per_cycle, p.transient_cycles, p.measure_cycles);
    std::cout << fmt::format("run it there: cd {} && lmp -in {}   (or mpirun -np N lmp -in {})\n",
                             a.out_dir, lammps_input_file, lammps_input_file);
    std::cout << fmt::format("then: vibrobed import lammps {}\n", a.out_dir);
    return 0;
}

int cmd_import(const ImportArgs& a) {
    const LammpsImport run = import_lammps(a.dir);
    std::string out = a.out_dir;
    std::unique_ptr<DirectoryLock> claim;
    if (out.empty()) {
        out = a.dir;
        claim = std::make_unique<DirectoryLock>(out, "import");
    } else {
        claim = claim_new_directory(out);
    }
    write_lammps_results(run, out);
    print_result(run, out);
    return 0;
}

} // namespace

int run_on_lammps(const RunConfig& config, const std::string& out_dir) {
    check_lammps_export(config);
    check_lammps_programs(config.lammps);
    const auto claim = claim_new_directory(out_dir);
    const LammpsImport run = run_lammps(config, (fs::path(out_dir) / "lammps").string());
    write_lammps_results(run, out_dir);
    print_result(run, out_dir);
    return 0;
}

void add_lammps_commands(CLI::App& app, std::function<int()>& action) {
    auto ea = std::make_shared<ExportArgs>();
    auto ia = std::make_shared<ImportArgs>();
    auto* exp = app.add_subcommand("export", "write a scenario as another program's input");
    exp->require_subcommand(1);
    auto* exl = exp->add_subcommand("lammps", "write DIR/in.lammps, a LAMMPS deck of the "
                                              "scenario's soft-sphere model (docs/lammps.md)");
    exl->add_option("scenario", ea->scenario, "scenario file (TOML)")->required();
    exl->add_option("--out", ea->out_dir, "output directory (new or empty)")->required();
    exl->add_option("--set", ea->sets, "override a key: key.path=value (TOML value)");
    auto* imp = app.add_subcommand("import", "read another program's run as vibrobed results");
    imp->require_subcommand(1);
    auto* iml = imp->add_subcommand("lammps", "turn the LAMMPS run of an exported deck into "
                                              "summary.json, profile.csv, timeseries.csv, final.csv and the trajectory");
    iml->add_option("dir", ia->dir, "the export directory, after its LAMMPS run")->required();
    iml->add_option("--out", ia->out_dir, "write the results here (new or empty; default DIR)");
    exl->callback([&action, ea] { action = [ea] { return cmd_export(*ea); }; });
    iml->callback([&action, ia] { action = [ia] { return cmd_import(*ia); }; });
}

} // namespace vibrobed
