#include "vibrobed/io/trajectory.hpp"

#include "vibrobed/core/dimension.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/trajectory_h5md.hpp"
#include "vibrobed/io/trajectory_vtk.hpp"
#include "vibrobed/io/trajectory_xyz.hpp"

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string_view>

namespace vibrobed {
namespace {

template <int Dim> struct TrajectoryFormat {
    std::string_view name;
    /// The file in the output directory that holds (or indexes) the trajectory.
    std::string_view file;
    /// Makes the writer of that file (its full path).
    std::unique_ptr<TrajectoryWriter<Dim>> (*make)(const std::string& path,
                                                   const TrajectoryInfo& info);
};

template <template <int> class W, int Dim>
std::unique_ptr<TrajectoryWriter<Dim>> make_writer(const std::string& path,
                                                   const TrajectoryInfo& info) {
    return std::make_unique<W<Dim>>(path, info);
}

/// The formats of output.trajectory, the default first. Adding a format: one row here, a
/// writer implementing TrajectoryWriter<Dim>, a section in docs/FORMATS.md.
template <int Dim>
constexpr std::array<TrajectoryFormat<Dim>, 3> formats = {{
    {"xyz", "snapshots.xyz", &make_writer<XyzWriter, Dim>},
    {"h5md", "trajectory.h5", &make_writer<H5mdWriter, Dim>},
    {"vtk", "trajectory.pvd", &make_writer<VtkWriter, Dim>},
}};

std::string allowed_names() {
    std::string s;
    for (const auto& f : formats<2>) s += (s.empty() ? "\"" : ", \"") + std::string(f.name) + "\"";
    return s;
}

} // namespace

TrajectoryInfo trajectory_info(const RunConfig& c) {
    const Scenario& s = c.scenario;
    TrajectoryInfo t;
    t.dimension = s.dim;
    t.scenario = resolved_json(c);
    t.gravity = s.gravity;
    const auto vertical = static_cast<std::size_t>(std::max(0, s.dim - 1));
    for (std::size_t k = 0; k < vertical; ++k) {
        // Width, depth, or the cylinder's bounding box 2R (axis at x = y = R).
        t.edges[k] = s.box.extent(static_cast<int>(k));
        t.periodic[k] = s.box.periodic_sides();
    }
    t.periodic[vertical] = s.box.periodic_vertical();
    t.edges[vertical] = s.box.open_top() ? 0.0 : s.box.height;
    return t;
}

std::vector<std::string> trajectory_format_names() {
    std::vector<std::string> names;
    for (const auto& f : formats<2>) names.emplace_back(f.name);
    return names;
}

std::string trajectory_file_name(const std::string& format) {
    for (const auto& f : formats<2>)
        if (f.name == format) return std::string(f.file);
    throw InputError("output.trajectory", "\"" + format + "\"", "must be one of " + allowed_names());
}

template <int Dim>
std::unique_ptr<TrajectoryWriter<Dim>> make_trajectory_writer(const std::string& format,
                                                              const std::string& dir,
                                                              const TrajectoryInfo& info) {
    for (const auto& f : formats<Dim>)
        if (f.name == format)
            return f.make((std::filesystem::path(dir) / f.file).string(), info);
    throw InputError("output.trajectory", "\"" + format + "\"", "must be one of " + allowed_names());
}

template std::unique_ptr<TrajectoryWriter<1>>
make_trajectory_writer<1>(const std::string&, const std::string&, const TrajectoryInfo&);
template std::unique_ptr<TrajectoryWriter<2>>
make_trajectory_writer<2>(const std::string&, const std::string&, const TrajectoryInfo&);
template std::unique_ptr<TrajectoryWriter<3>>
make_trajectory_writer<3>(const std::string&, const std::string&, const TrajectoryInfo&);

AnyTrajectoryWriter::AnyTrajectoryWriter(const std::string& format, const std::string& dir,
                                         const TrajectoryInfo& info)
    : writer_(with_dimension(info.dimension, [&](auto d) -> decltype(writer_) {
          return make_trajectory_writer<decltype(d)::value>(format, dir, info);
      })) {}

AnyTrajectoryWriter::AnyTrajectoryWriter(const std::string& dir, const TrajectoryInfo& info,
                                         std::size_t keep_frames)
    : writer_(with_dimension(info.dimension, [&](auto d) -> decltype(writer_) {
          constexpr int D = decltype(d)::value;
          return std::make_unique<XyzWriter<D>>(
              (std::filesystem::path(dir) / trajectory_file_name("xyz")).string(), info,
              keep_frames);
      })) {}

void AnyTrajectoryWriter::write(const AnySnapshot& snapshot, std::size_t cycle) {
    std::visit(
        [&](auto& w) {
            std::visit(
                [&](const auto& s) {
                    if constexpr (requires { w->write(s, cycle); }) w->write(s, cycle);
                    else
                        throw std::invalid_argument(
                            "AnyTrajectoryWriter: a frame of another dimension");
                },
                snapshot);
        },
        writer_);
}

void AnyTrajectoryWriter::commit() {
    std::visit([](auto& w) { w->commit(); }, writer_);
}

std::size_t AnyTrajectoryWriter::frames() const {
    return std::visit([](const auto& w) { return w->frames(); }, writer_);
}

} // namespace vibrobed
