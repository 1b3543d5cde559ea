#include "vibrobed/io/writers.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>

namespace vibrobed {

namespace fs = std::filesystem;

bool prepare_output_directory(const std::string& dir) {
    std::error_code ec;
    if (fs::exists(dir, ec)) {
        if (!fs::is_directory(dir, ec))
            throw InputError(fmt::format("--out {}: exists and is not a directory", dir));
        if (!fs::is_empty(dir, ec))
            throw InputError(fmt::format("--out {}: exists and is not empty; nothing is "
                                         "overwritten, choose a new directory",
                                         dir));
        return false;
    }
    fs::create_directories(dir, ec);
    if (ec) throw InputError(fmt::format("--out {}: cannot be created ({})", dir, ec.message()));
    return true;
}

void write_file_atomic(const std::string& path, const std::string& content) {
    const std::string tmp = path + ".tmp";
    std::error_code ec;
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << content;
        out.flush();
        if (!out) {
            const int err = errno;
            out.close();
            fs::remove(tmp, ec); // never leave a partial temporary behind
            throw std::runtime_error(fmt::format("cannot write {} ({})", path, std::strerror(err)));
        }
    }
    fs::rename(tmp, path, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw std::runtime_error(fmt::format("cannot write {} ({})", path, ec.message()));
    }
}

std::string comment_header(const nlohmann::json& scenario) {
    return fmt::format("# vibrobed {} engine={} seed={}\n# scenario: {}\n", version,
                       scenario.value("engine", "?"), scenario.value("seed", 0ULL),
                       scenario.dump());
}

std::string profile_csv(const Measurement& m, const nlohmann::json& scenario) {
    std::string out = comment_header(scenario);
    const double hcm = m.com_height_phase0.mean;
    out += fmt::format("# h_cm = {:.17g} m (phase zero); rho0 = 1/h_cm; outside_fraction = {:.6g}\n",
                       hcm, m.profile.outside_fraction());
    out += "h,rho,h_over_hcm,rho_over_rho0\n";
    for (std::size_t k = 0; k < m.profile.bins(); ++k) {
        const double h = m.profile.bin_centre(k);
        const double rho = m.profile.density(k);
        out += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g}\n", h, rho, hcm > 0 ? h / hcm : 0.0,
                           rho * hcm);
    }
    return out;
}

std::string timeseries_csv(const Measurement& m, const nlohmann::json& scenario) {
    std::string out = comment_header(scenario);
    out += "cycle,time,h_cm_phase0,h_cm_cycle_mean,kinetic_energy,potential_energy,"
           "pair_collisions,wall_collisions,plate_collisions,max_overlap\n";
    for (const auto& r : m.cycles)
        out += fmt::format("{},{:.12g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{},{:.6g}\n", r.cycle,
                           r.time, r.com_height, r.cycle_mean_height, r.kinetic_energy,
                           r.potential_energy, r.collisions.pair, r.collisions.wall,
                           r.collisions.plate, r.max_overlap);
    return out;
}

XyzWriter::XyzWriter(std::string path, nlohmann::json scenario, double box_width)
    : path_(std::move(path)), out_(path_ + ".tmp", std::ios::binary | std::ios::trunc),
      scenario_(std::move(scenario)), width_(box_width) {
    if (!out_) throw std::runtime_error(fmt::format("cannot write {}.tmp", path_));
}

template <int Dim> void XyzWriter::write(const Snapshot<Dim>& s, std::size_t cycle) {
    double zmax = 0.0;
    double dmax = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        zmax = std::max(zmax, s.position[i].z() + 0.5 * s.diameter[i]);
        dmax = std::max(dmax, s.diameter[i]);
    }
    const double height = std::max(zmax, dmax);
    out_ << s.size() << '\n';
    out_ << fmt::format("Lattice=\"{:.9g} 0 0 0 {:.9g} 0 0 0 {:.9g}\" Origin=\"0 0 0\" "
                        "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 Time={:.12g} "
                        "cycle={} plate_z={:.9g} plate_vz={:.9g} pbc=\"F F F\" vibrobed=\"{}\" "
                        "seed={}\n",
                        width_, Dim == 3 ? width_ : dmax, height, s.time, cycle, s.plate_position,
                        s.plate_velocity, version, scenario_.value("seed", 0ULL));
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto& r = s.position[i];
        const auto& v = s.velocity[i];
        if constexpr (Dim == 2)
            out_ << fmt::format("B {:.9g} 0 {:.9g} {:.9g} 0 {:.9g} {:.9g}\n", r[0], r[1], v[0], v[1],
                                0.5 * s.diameter[i]);
        else
            out_ << fmt::format("B {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", r[0], r[1],
                                r[2], v[0], v[1], v[2], 0.5 * s.diameter[i]);
    }
    ++frames_;
}

XyzWriter::~XyzWriter() {
    if (committed_) return;
    out_.close();
    std::error_code ec;
    fs::remove(path_ + ".tmp", ec);
}

void XyzWriter::commit() {
    out_.flush();
    const bool ok = static_cast<bool>(out_);
    out_.close();
    std::error_code ec;
    if (ok) fs::rename(path_ + ".tmp", path_, ec);
    if (!ok || ec) {
        fs::remove(path_ + ".tmp", ec);
        throw std::runtime_error(fmt::format("cannot write {} (the disk may be full)", path_));
    }
    committed_ = true;
}

template void XyzWriter::write<2>(const Snapshot<2>&, std::size_t);
template void XyzWriter::write<3>(const Snapshot<3>&, std::size_t);

} // namespace vibrobed
