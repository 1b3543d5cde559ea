#pragma once
// The analysis subcommands of the CLI: `sweep` (with `sweep slurm` and `sweep collect`) and
// `fit` (docs/sweeps.md).
#include "vibrobed/core/cancel.hpp"

#include <CLI/CLI.hpp>
#include <functional>

namespace vibrobed {

/// Registers the subcommands on app. After app.parse(), action is set to the callable to
/// run if one of them was selected (returns the exit status; throws InputError,
/// SimulationError like the other commands). cancel: the CLI's stop request (signals),
/// watched by sweeps.
void add_analysis_commands(CLI::App& app, std::function<int()>& action,
                           const CancelToken* cancel);

} // namespace vibrobed
