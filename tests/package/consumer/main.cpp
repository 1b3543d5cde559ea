// consumer SCENARIO.toml [key=value ...]: runs the scenario with the installed library and
// prints its summary.json (timing fields removed) on stdout.
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/runner/run.hpp"

#include <iostream>

int main(int argc, char** argv) {
    if (argc < 2) return 2;
    try {
        const auto config = vibrobed::load_scenario_file(argv[1], {argv + 2, argv + argc});
        auto summary = vibrobed::summary_json(config, vibrobed::run_scenario(config));
        summary.erase("wall_seconds");
        summary.erase("events_per_wall_second");
        std::cout << summary.dump() << '\n';
    } catch (const std::exception& e) {
        std::cerr << e.what() << '\n';
        return 1;
    }
    return 0;
}
