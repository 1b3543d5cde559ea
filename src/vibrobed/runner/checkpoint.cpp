#include "vibrobed/runner/checkpoint.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_document.hpp"
#include "vibrobed/io/scenario_toml.hpp"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <fmt/format.h>

namespace vibrobed {
namespace {

/// The key of an override "key=value" (spaces around the key dropped).
std::pair<std::string, std::string> split_override(const std::string& o) {
    const auto eq = o.find('=');
    auto trim = [](std::string s) {
        const auto a = s.find_first_not_of(" \t");
        const auto b = s.find_last_not_of(" \t");
        return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    };
    if (eq == std::string::npos) return {trim(o), ""};
    return {trim(o.substr(0, eq)), trim(o.substr(eq + 1))};
}

/// The resolved scenario without the keys a resume may change.
nlohmann::json fixed_part(nlohmann::json j) {
    if (j.contains("run") && j["run"].is_object()) {
        j["run"].erase("measure_cycles");
        j["run"].erase("threads");
    }
    j.erase("output");
    return j;
}

/// The state CSV a checkpointed run started from, as the run read it: the "init" payload
/// field (what the engines were built from) with the digest of the file's bytes that the
/// header keeps. Null when the run did not start from a file, or for a checkpoint written
/// before the header kept the digest (the file is then read again).
std::shared_ptr<const StateFile> checkpointed_state_file(const CheckpointFile& f,
                                                         const std::string& where) {
    const auto& h = f.header;
    const auto& sc = h["scenario"];
    if (!sc.contains("particles") || !sc["particles"].is_object()) return nullptr;
    const auto initial = sc["particles"].value("initial", std::string());
    if (initial.empty() || initial == "lattice" || initial == "random") return nullptr;
    if (!h.contains("inputs") || !h["inputs"].is_object() ||
        !h["inputs"].contains("particles.initial") || !h["inputs"]["particles.initial"].is_string())
        return nullptr;
    const std::string digest = h["inputs"]["particles.initial"].get<std::string>();
    constexpr std::string_view prefix = "fnv1a64:";
    if (digest.rfind(prefix, 0) != 0)
        throw InputError(where + ": not a usable checkpoint (the initial state's digest \"" +
                         digest + "\" is not fnv1a64:...)");
    auto file = std::make_shared<StateFile>();
    file->path = initial;
    file->digest = digest.substr(prefix.size());
    const int dim = h.value("dimension", 0);
    auto take = [&]<int D>() {
        ParticleState<D> init;
        checkpoint::Reader r(f.payload, where);
        r.field("init", init);
        file->beads = init.size();
        file->has_spin = !init.spin.empty();
        file->state = std::move(init);
    };
    if (dim == 1) take.template operator()<1>();
    else if (dim == 2) take.template operator()<2>();
    else if (dim == 3) take.template operator()<3>();
    else throw InputError(where + ": not a usable checkpoint (dimension " + std::to_string(dim) + ")");
    return file;
}

} // namespace

nlohmann::json run_checkpoint_header(const RunConfig& c, const SamplerState& st, double time,
                                     std::uint64_t frames) {
    nlohmann::json h;
    h["format"] = "vibrobed checkpoint";
    h["identity"] = checkpoint_build_identity();
    h["engine"] = engine_name(c.engine);
    h["dimension"] = c.scenario.dim;
    h["scenario"] = resolved_json(c);
    // The digest of the state CSV the run started from ({} without one): a resume takes the
    // initial state from the payload and needs the file no more.
    h["inputs"] = input_digests(c);
    std::error_code ec;
    const auto cwd = std::filesystem::current_path(ec);
    h["base_dir"] = ec ? std::string(".") : cwd.string();
    const bool complete = st.cycle_closed && st.next_sample == c.run.measure_cycles * c.run.samples_per_cycle;
    h["progress"] = {{"trajectory_frames", frames},
                     {"transient_cycles_done", st.transient_done},
                     {"measure_cycles_done", st.cycles.size()},
                     // Cycles whose first sample is taken (one more than done while a cycle
                     // is under way): a resume must measure at least these.
                     {"measure_cycles_begun", st.h0_series.size()},
                     {"measuring", st.measuring},
                     {"time", time},
                     {"complete", complete}};
    return h;
}

bool resume_may_change(const std::string& key) {
    return key == "run.measure_cycles" || key == "run.threads" || key.rfind("output.", 0) == 0;
}

RunConfig resume_config(const CheckpointFile& f, const std::vector<std::string>& overrides,
                        const std::string& where) {
    const auto& h = f.header;
    if (!h.contains("scenario") || !h["scenario"].is_object() || !h.contains("progress"))
        throw InputError(where + ": not a usable checkpoint (no scenario in its header)");
    const bool measuring = h["progress"].value("measuring", false);
    for (const auto& o : overrides) {
        const auto [key, value] = split_override(o);
        if (!resume_may_change(key))
            throw InputError(key, value,
                             "a resumed run keeps its scenario; only run.measure_cycles, "
                             "run.threads and output.* may change");
        if (measuring && (key == "output.profile_bins" || key == "output.profile_phases"))
            throw InputError(key, value,
                             "the measurement has begun with the checkpoint's profile; it cannot "
                             "change on resume");
    }
    const ScenarioDocument doc =
        ScenarioDocument::from_json(h["scenario"], h.value("base_dir", std::string(".")));
    RunConfig c = doc.config(overrides, checkpointed_state_file(f, where));
    // The state CSV's path as the run spelled it: a relative one was relative to the directory
    // the run started in (base_dir), against which the parse above resolved it again, so
    // both name the same file. Keeping the run's spelling keeps summary.json as the
    // uninterrupted run's.
    if (c.scenario.particles.initial == InitialPlacement::file &&
        h["scenario"]["particles"]["initial"].is_string())
        c.scenario.particles.initial_file = h["scenario"]["particles"]["initial"].get<std::string>();
    if (fixed_part(resolved_json(c)) != fixed_part(h["scenario"]))
        throw InputError(where + ": this build resolves the checkpoint's scenario differently "
                                 "(another version); resume it with the build that wrote it");
    if (h["progress"].value("trajectory_frames", std::uint64_t{0}) > 0 &&
        c.output.snapshot_interval > 0 && c.output.trajectory != "xyz")
        throw InputError("output.trajectory", "\"" + c.output.trajectory + "\"",
                         "a resumed run continues only an xyz trajectory; resume with "
                         "output.snapshot_interval = 0, or run again");
    const auto done = h["progress"].value("measure_cycles_done", std::uint64_t{0});
    const auto begun = std::max(done, h["progress"].value("measure_cycles_begun", done));
    if (c.run.measure_cycles < begun)
        throw InputError("run.measure_cycles", fmt::format("{}", c.run.measure_cycles),
                         begun == done
                             ? fmt::format("the checkpoint has measured {} cycles already; a "
                                           "resume can only keep or extend the measurement",
                                           done)
                             : fmt::format("the checkpoint has measured {} cycles and is within "
                                           "cycle {}; a resume can only finish it (>= {})",
                                           done, begun, begun));
    return c;
}

std::vector<std::string> check_checkpoint_machine(const CheckpointFile& f, const std::string& where,
                                                  bool allow) {
    const auto diffs =
        checkpoint_identity_differences(f.header.value("identity", nlohmann::json::object()));
    if (diffs.empty() || allow) return diffs;
    std::string list;
    for (const auto& d : diffs) list += (list.empty() ? "" : "; ") + d;
    throw InputError(fmt::format(
        "{}: written by another build or kind of CPU ({}), so the resumed run would not be the "
        "same bits as the uninterrupted one; resume it where it was written, or pass "
        "--allow-different-machine to continue anyway",
        where, list));
}

} // namespace vibrobed
