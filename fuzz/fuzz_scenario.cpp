// Fuzz harness for the scenario parser and the validation before a run (io/scenario_toml.hpp,
// runner/preflight.hpp): TOML text in, a RunConfig or InputError out. An accepted scenario
// is checked by preflight (derived parameters, resources, the initial state) under small
// limits, so that the harness never allocates a big bed, and its resolved form must parse
// again to the same resolved form.
#include "fuzz_common.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/scenario_document.hpp"
#include "vibrobed/runner/preflight.hpp"

namespace {

using namespace vibrobed;

ResourceLimits small_limits() {
    ResourceLimits l;
    l.memory_bytes = 64.0 * 1024 * 1024;
    l.memory_source = "the fuzz harness";
    l.md_particle_steps = 1e9;
    l.ed_events = 1e8;
    return l;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Relative paths (particles.initial) resolve inside the seed corpus' data directory.
    const std::string base_dir = VIBROBED_FUZZ_DATA_DIR;
    fuzz::expect_input_errors_only([&] {
        const RunConfig c = parse_scenario(fuzz::as_text(data, size), base_dir);
        const auto resolved = resolved_json(c);
        (void)preflight(c, small_limits());
        // The resolved scenario is a scenario: it must be accepted again, unchanged.
        // (box.height is written as 0 with an open top, a key a file may not give.)
        nlohmann::json j = resolved;
        if (j.contains("box") && j["box"].value("top", "") == "open") j["box"].erase("height");
        RunConfig again;
        try {
            again = ScenarioDocument::from_json(j, base_dir).config();
        } catch (const InputError& e) {
            fuzz::finding(std::string("the resolved scenario is refused: ") + e.what());
        }
        if (resolved_json(again) != resolved) fuzz::finding("the resolved scenario changed");
    });
    return 0;
}
