#include "vibrobed/io/trajectory_xyz.hpp"

#include "vibrobed/core/version.hpp"
#include "vibrobed/io/writers.hpp"

#include <fmt/format.h>
#include <stdexcept>

namespace vibrobed {

template <int Dim>
XyzWriter<Dim>::XyzWriter(std::string path, TrajectoryInfo info)
    : path_(std::move(path)), out_(path_ + ".tmp", std::ios::binary | std::ios::trunc),
      info_(std::move(info)) {
    if (!out_) throw std::runtime_error(fmt::format("cannot write {}.tmp", path_));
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
