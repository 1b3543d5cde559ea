#include "vibrobed/analysis/run_directory.hpp"

#include "vibrobed/analysis/run_id.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/writers.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace vibrobed {
namespace fs = std::filesystem;
namespace {

std::optional<std::string> slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return std::nullopt;
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

nlohmann::json read_json(const fs::path& p) {
    const auto text = slurp(p);
    if (!text) throw InputError(fmt::format("{}: missing or unreadable", p.string()));
    try {
        return nlohmann::json::parse(*text);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("{}: not valid JSON ({})", p.string(), e.what()));
    }
}

} // namespace

std::string utc_now_iso8601() {
    const auto now = std::chrono::system_clock::now();
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch());
    const std::time_t secs = static_cast<std::time_t>(ms.count() / 1000);
    std::tm tm{};
    gmtime_r(&secs, &tm);
    return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", tm.tm_year + 1900,
                       tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                       ms.count() % 1000);
}

std::string run_directory_path(const std::string& out_dir, const std::string& run_id) {
    return (fs::path(out_dir) / "runs" / run_id).string();
}

void write_run_directory(const std::string& out_dir, const RunRecord& r) {
    // Durable in this order (docs/reliability.md): the directory entry, then each file
    // (written, fsynced, renamed, directory fsynced), summary.json last. A crash at any
    // moment leaves either a complete directory (summary.json present, every other file on
    // disk before it) or one without summary.json, which is rerun.
    const fs::path dir = run_directory_path(out_dir, r.run_id);
    create_directories_durably(dir.string());
    fs::remove(dir / "error.txt");
    fs::remove(dir / "error.json");
    write_file_atomic((dir / "profile.csv").string(), r.profile_csv);
    if (!r.timeseries_csv.empty())
        write_file_atomic((dir / "timeseries.csv").string(), r.timeseries_csv);
    if (!r.final_csv.empty()) write_file_atomic((dir / "final.csv").string(), r.final_csv);
    nlohmann::json sp = {{"engine", r.engine}, {"scenario", r.scenario}, {"version", r.version}};
    if (!r.inputs.empty()) sp["inputs"] = r.inputs; // only with input files: ids stay stable
    write_file_atomic((dir / "signac_statepoint.json").string(), sp.dump() + "\n");
    const nlohmann::json doc = {{"run_id", r.run_id},           {"params", r.params},
                                {"point_index", r.point_index}, {"started_at", r.started_at},
                                {"finished_at", r.finished_at}};
    write_file_atomic((dir / "signac_job_document.json").string(), doc.dump(2) + "\n");
    // Last: its presence marks the directory complete.
    write_file_atomic((dir / "summary.json").string(), summary_to_json(r.summary).dump(2) + "\n");
}

std::optional<RunRecord> read_run_directory(const std::string& run_dir) {
    const fs::path dir(run_dir);
    if (!fs::exists(dir / "summary.json")) return std::nullopt;
    RunRecord r;
    r.summary = summary_from_json(read_json(dir / "summary.json"));
    const auto sp = read_json(dir / "signac_statepoint.json");
    const auto doc = read_json(dir / "signac_job_document.json");
    const auto profile = slurp(dir / "profile.csv");
    if (!profile) throw InputError(fmt::format("{}: missing profile.csv", run_dir));
    try {
        r.engine = sp.at("engine").get<std::string>();
        r.version = sp.at("version").get<std::string>();
        r.scenario = sp.at("scenario");
        r.inputs = sp.value("inputs", nlohmann::json::object());
        r.run_id = doc.at("run_id").get<std::string>();
        r.params = doc.at("params");
        r.point_index = doc.at("point_index").get<std::int64_t>();
        r.started_at = doc.at("started_at").get<std::string>();
        r.finished_at = doc.at("finished_at").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("{}: incomplete statepoint or job document ({})", run_dir, e.what()));
    }
    r.profile_csv = *profile;
    r.timeseries_csv = slurp(dir / "timeseries.csv").value_or("");
    r.final_csv = slurp(dir / "final.csv").value_or("");
    const std::string expect = make_run_id(r.scenario, r.engine, r.version, r.inputs);
    if (r.run_id != expect)
        throw InputError(fmt::format("{}: run_id = \"{}\" but its statepoint hashes to \"{}\"",
                                     run_dir, r.run_id, expect));
    if (dir.filename().string() != expect)
        throw InputError(fmt::format("{}: the directory is named \"{}\" but holds run \"{}\" "
                                     "(renamed?)",
                                     run_dir, dir.filename().string(), expect));
    return r;
}

void write_run_error(const std::string& out_dir, const std::string& run_id,
                     const RunFailure& f) {
    const fs::path dir = run_directory_path(out_dir, run_id);
    create_directories_durably(dir.string());
    write_file_atomic((dir / "error.txt").string(), f.kind + ": " + f.message + "\n");
    const nlohmann::json j = {{"kind", f.kind}, {"message", f.message}, {"build", f.build}};
    write_file_atomic((dir / "error.json").string(), j.dump(2) + "\n");
}

std::optional<RunFailure> read_run_error(const std::string& out_dir, const std::string& run_id) {
    std::ifstream in(fs::path(run_directory_path(out_dir, run_id)) / "error.json");
    if (!in) return std::nullopt;
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("kind") || !j["kind"].is_string() ||
        !j.contains("message") || !j["message"].is_string() || !j.contains("build") ||
        !j["build"].is_string())
        return std::nullopt;
    return RunFailure{j["kind"].get<std::string>(), j["message"].get<std::string>(),
                      j["build"].get<std::string>()};
}

} // namespace vibrobed
