#pragma once
// VTK XML trajectory for ParaView: one PolyData file (.vtp) per frame in DIR/trajectory/
// and the index DIR/trajectory.pvd (a ParaView collection with each frame's time).
// docs/FORMATS.md.
#include "vibrobed/io/trajectory.hpp"

#include <string>
#include <utility>
#include <vector>

namespace vibrobed {

/// Writes frames as trajectory/cycle_KKKKKK.vtp (K = measured cycle): the bead centres as
/// points (3D; in 2D (x, 0, z), in 1D (0, 0, z), as in the XYZ file), one vertex cell per
/// bead, point data velocity, spin (as the 3D angular-velocity vector; absent in 1D),
/// diameter and mass, field data TimeValue, cycle, plate_position and plate_velocity.
/// Frames are written to trajectory.tmp/; commit() syncs them, renames the directory to
/// trajectory/ and then writes trajectory.pvd, so an existing .pvd is a complete trajectory.
template <int Dim> class VtkWriter final : public TrajectoryWriter<Dim> {
  public:
    /// pvd_path: the index file, DIR/trajectory.pvd; frames go beside it.
    VtkWriter(std::string pvd_path, TrajectoryInfo info);
    void write(const Snapshot<Dim>& s, std::size_t cycle) override;
    void commit() override;
    [[nodiscard]] std::size_t frames() const override { return index_.size(); }

  private:
    std::string pvd_path_;
    std::string frames_dir_;      // DIR/trajectory
    std::string frames_tmp_dir_;  // DIR/trajectory.tmp
    TrajectoryInfo info_;
    /// (time [s], file name relative to the frames directory) per frame.
    std::vector<std::pair<double, std::string>> index_;
};

extern template class VtkWriter<1>;
extern template class VtkWriter<2>;
extern template class VtkWriter<3>;

} // namespace vibrobed
