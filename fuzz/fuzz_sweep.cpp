// Fuzz harness for the sweep parser and expansion (analysis/sweep_spec.hpp): sweep TOML in,
// a SweepSpec or InputError out. The number of points is computed without expanding; sweeps
// of at most 64 points are expanded and, up to 8 points, planned (every point loaded and
// preflighted against the base scenario of the corpus' data directory) under small limits.
#include "fuzz_common.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace vibrobed;
    const std::string path = std::string(VIBROBED_FUZZ_DATA_DIR) + "/sweep.toml";
    fuzz::expect_input_errors_only([&] {
        const SweepSpec spec = parse_sweep(std::string(fuzz::as_text(data, size)), path);
        const double n = sweep_point_count(spec);
        if (!(n >= 1.0)) fuzz::finding("a sweep without points was accepted");
        if (n > 64.0) return;
        const auto points = expand_sweep(spec, EngineKind::md);
        if (static_cast<double>(points.size()) != n)
            fuzz::finding("sweep_point_count differs from the expansion");
        if (n > 8.0) return;
        ResourceLimits l;
        l.memory_bytes = 64.0 * 1024 * 1024;
        l.memory_source = "the fuzz harness";
        l.md_particle_steps = 1e9;
        l.ed_events = 1e8;
        (void)plan_sweep(spec, l);
    });
    return 0;
}
