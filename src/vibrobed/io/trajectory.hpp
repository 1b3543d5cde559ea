#pragma once
// Trajectory files: one frame at phase zero every output.snapshot_interval measured cycles,
// in the format chosen by output.trajectory (docs/FORMATS.md). Every format implements
// TrajectoryWriter<Dim>; the CLI picks one by name from the table in trajectory.cpp (the
// only place that lists the formats).
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/observe/snapshot.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

namespace vibrobed {

/// What a trajectory records besides the frames: the box and the resolved scenario.
struct TrajectoryInfo {
    /// Spatial dimension D of the data (1, 2 or 3).
    int dimension = 2;
    /// The resolved scenario (summary.json's "scenario").
    nlohmann::json scenario = nlohmann::json::object();
    /// Per axis (the last is vertical): the box edge [m] and whether the axis is periodic.
    /// Horizontal axes: the width L. Vertical: the lid height or vertical period H, or 0
    /// for an open top (writers then use the top of the highest bead of each frame).
    std::array<double, 3> edges{};
    std::array<bool, 3> periodic{};
    /// Gravity g [m/s^2], for the potential energy of a frame.
    double gravity = 0.0;
};

/// The trajectory description of a run configuration.
[[nodiscard]] TrajectoryInfo trajectory_info(const RunConfig& config);

/// Vertical box extent of a frame [m]: the lid height or vertical period when the box has
/// one (info.edges), else the top of the highest bead (at least one bead diameter).
template <int Dim> double frame_height(const Snapshot<Dim>& s, const TrajectoryInfo& info) {
    if (info.edges[Dim - 1] > 0.0) return info.edges[Dim - 1];
    double zmax = 0.0;
    double dmax = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        zmax = std::max(zmax, s.position[i].z() + 0.5 * s.diameter[i]);
        dmax = std::max(dmax, s.diameter[i]);
    }
    return std::max(zmax, dmax);
}

/// A trajectory being written. Frames go to a temporary name; commit() finishes the file
/// (or files), flushes them to disk and renames them into place, so a trajectory under its
/// final name is complete. A writer destroyed without commit() leaves only the temporary.
template <int Dim> class TrajectoryWriter {
  public:
    virtual ~TrajectoryWriter() = default;
    /// Appends the frame of phase zero of measured cycle `cycle` (k = 0, 1, ...).
    virtual void write(const Snapshot<Dim>& snapshot, std::size_t cycle) = 0;
    /// Completes the trajectory and moves it into place.
    virtual void commit() = 0;
    /// Frames written so far.
    [[nodiscard]] virtual std::size_t frames() const = 0;
};

/// The format names accepted by output.trajectory, the default first ("xyz", "h5md", "vtk").
[[nodiscard]] std::vector<std::string> trajectory_format_names();

/// The file a format writes in the output directory ("snapshots.xyz", "trajectory.h5",
/// "trajectory.pvd"; VTK frames go to trajectory/ beside the .pvd index).
[[nodiscard]] std::string trajectory_file_name(const std::string& format);

/// A writer of the named format into directory dir. Throws InputError for an unknown
/// format.
template <int Dim>
[[nodiscard]] std::unique_ptr<TrajectoryWriter<Dim>>
make_trajectory_writer(const std::string& format, const std::string& dir,
                       const TrajectoryInfo& info);

/// A trajectory writer of the run's dimension (info.dimension), chosen once at run time:
/// what the CLI holds, fed with the runner's AnySnapshot frames.
class AnyTrajectoryWriter {
  public:
    /// A writer of the named format for info.dimension in directory dir. Throws InputError
    /// for an unknown format or dimension.
    AnyTrajectoryWriter(const std::string& format, const std::string& dir,
                        const TrajectoryInfo& info);
    /// Continues the xyz trajectory in dir of a resumed run (XyzWriter's keep_frames
    /// constructor): its first keep_frames frames stay, new frames follow them.
    AnyTrajectoryWriter(const std::string& dir, const TrajectoryInfo& info, std::size_t keep_frames);
    /// Appends a frame; throws std::invalid_argument if its dimension is not the writer's.
    void write(const AnySnapshot& snapshot, std::size_t cycle);
    void commit();
    [[nodiscard]] std::size_t frames() const;

  private:
    std::variant<std::unique_ptr<TrajectoryWriter<1>>, std::unique_ptr<TrajectoryWriter<2>>,
                 std::unique_ptr<TrajectoryWriter<3>>>
        writer_;
};

extern template std::unique_ptr<TrajectoryWriter<1>>
make_trajectory_writer<1>(const std::string&, const std::string&, const TrajectoryInfo&);
extern template std::unique_ptr<TrajectoryWriter<2>>
make_trajectory_writer<2>(const std::string&, const std::string&, const TrajectoryInfo&);
extern template std::unique_ptr<TrajectoryWriter<3>>
make_trajectory_writer<3>(const std::string&, const std::string&, const TrajectoryInfo&);

} // namespace vibrobed
