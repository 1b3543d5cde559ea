#pragma once
// The LAMMPS subcommands of the CLI (docs/lammps.md): `export lammps SCENARIO --out DIR`
// writes the input deck, `import lammps DIR [--out DIR2]` turns its run into vibrobed's
// results; and `run --engine lammps` does both around a LAMMPS process.
#include "vibrobed/io/run_config.hpp"

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace vibrobed {

/// Registers `export` and `import` on app; after app.parse(), action is set to the
/// callable to run if one of them was selected (returns the exit status).
void add_lammps_commands(CLI::App& app, std::function<int()>& action);

/// `vibrobed run` of a configuration with engine "lammps": out_dir (new or empty) gets the
/// deck and LAMMPS's files in out_dir/lammps/ and summary.json, profile.csv, timeseries.csv.
int run_on_lammps(const RunConfig& config, const std::string& out_dir);

} // namespace vibrobed
