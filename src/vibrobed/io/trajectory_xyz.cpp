#include "vibrobed/io/trajectory_xyz.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/writers.hpp"

#include <fmt/format.h>
#include <sstream>
#include <stdexcept>

namespace vibrobed {

template <int Dim>
XyzWriter<Dim>::XyzWriter(std::string path, TrajectoryInfo info)
    : path_(std::move(path)), out_(path_ + ".tmp", std::ios::binary | std::ios::trunc),
      info_(std::move(info)) {
    if (!out_) throw std::runtime_error(fmt::format("cannot write {}.tmp", path_));
}

namespace {

/// The first `frames` frames of an extended-XYZ file's text (a frame: the bead count N, a
/// comment line, N bead lines).
std::string first_frames(const std::string& text, std::size_t frames, const std::string& path) {
    std::size_t at = 0;
    for (std::size_t f = 0; f < frames; ++f) {
        const std::size_t eol = text.find('\n', at);
        if (eol == std::string::npos)
            throw InputError(fmt::format(
                "{}: the checkpoint counts {} trajectory frames, the file holds {} (lost with the "
                "machine?); resume with --set output.snapshot_interval=0 to continue without it",
                path, frames, f));
        const std::size_t n = std::stoul(text.substr(at, eol - at));
        at = eol + 1;
        for (std::size_t line = 0; line < n + 1; ++line) {
            const std::size_t e = text.find('\n', at);
            if (e == std::string::npos)
                throw InputError(fmt::format(
                    "{}: frame {} of the {} the checkpoint counts is truncated; resume with "
                    "--set output.snapshot_interval=0 to continue without it",
                    path, f, frames));
            at = e + 1;
        }
    }
    return text.substr(0, at);
}

std::string slurp_if_exists(const std::string& path, bool& found) {
    std::ifstream in(path, std::ios::binary);
    found = static_cast<bool>(in);
    std::ostringstream ss;
    if (found) ss << in.rdbuf();
    return ss.str();
}

} // namespace

template <int Dim>
XyzWriter<Dim>::XyzWriter(std::string path, TrajectoryInfo info, std::size_t keep_frames)
    : path_(std::move(path)), info_(std::move(info)) {
    std::string kept;
    if (keep_frames > 0) {
        bool found = false;
        std::string text = slurp_if_exists(path_ + ".tmp", found);
        std::string from = path_ + ".tmp";
        if (!found) {
            text = slurp_if_exists(path_, found);
            from = path_;
        }
        if (!found)
            throw InputError(fmt::format("{}: the trajectory to continue is missing; resume with "
                                         "--set output.snapshot_interval=0 to continue without it",
                                         path_));
        kept = first_frames(text, keep_frames, from);
    }
    out_.open(path_ + ".tmp", std::ios::binary | std::ios::trunc);
    if (!out_) throw std::runtime_error(fmt::format("cannot write {}.tmp", path_));
    out_ << kept;
    frames_ = keep_frames;
}

template <int Dim> void XyzWriter<Dim>::write(const Snapshot<Dim>& s, std::size_t cycle) {
    double dmax = 0.0;
    for (const double d : s.diameter) dmax = std::max(dmax, d);
    // The cell: L (x) by L (y, 3D) or one bead diameter (the slab of a 2D bed, a 1D column)
    // by the box height or the top of the highest bead.
    const double lx = Dim >= 2 ? info_.edges[0] : dmax;
    const double ly = Dim == 3 ? info_.edges[1] : dmax;
    const auto flag = [&](int axis) { return info_.periodic[static_cast<std::size_t>(axis)] ? 'T' : 'F'; };
    const char px = Dim >= 2 ? flag(0) : 'F';
    const char py = Dim == 3 ? flag(1) : 'F';
    const char pz = flag(Dim - 1);
    out_ << s.size() << '\n';
    out_ << fmt::format("Lattice=\"{:.9g} 0 0 0 {:.9g} 0 0 0 {:.9g}\" Origin=\"0 0 0\" "
                        "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 Time={:.12g} "
                        "cycle={} plate_z={:.9g} plate_vz={:.9g} pbc=\"{} {} {}\" vibrobed=\"{}\" "
                        "seed={}\n",
                        lx, ly, frame_height(s, info_), s.time, cycle, s.plate_position,
                        s.plate_velocity, px, py, pz, version,
                        info_.scenario.value("seed", 0ULL));
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto& r = s.position[i];
        const auto& v = s.velocity[i];
        const double radius = 0.5 * s.diameter[i];
        if constexpr (Dim == 1)
            out_ << fmt::format("B 0 0 {:.9g} 0 0 {:.9g} {:.9g}\n", r[0], v[0], radius);
        else if constexpr (Dim == 2)
            out_ << fmt::format("B {:.9g} 0 {:.9g} {:.9g} 0 {:.9g} {:.9g}\n", r[0], r[1], v[0],
                                v[1], radius);
        else
            out_ << fmt::format("B {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", r[0], r[1],
                                r[2], v[0], v[1], v[2], radius);
    }
    // Whole frames reach the file at once (not only at commit), so a resumed run finds
    // every frame its checkpoint counts even after kill -9.
    out_.flush();
    ++frames_;
}

template <int Dim> void XyzWriter<Dim>::commit() {
    out_.flush();
    out_.close();
    if (!out_) throw std::runtime_error(fmt::format("cannot write {}.tmp", path_));
    commit_file(path_ + ".tmp", path_);
}

template class XyzWriter<1>;
template class XyzWriter<2>;
template class XyzWriter<3>;

} // namespace vibrobed
