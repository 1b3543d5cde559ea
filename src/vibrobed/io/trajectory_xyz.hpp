#pragma once
// Extended XYZ trajectory (OVITO, ASE): DIR/snapshots.xyz, one frame per snapshot
// (docs/FORMATS.md).
#include "vibrobed/io/trajectory.hpp"

#include <fstream>
#include <string>

namespace vibrobed {

/// Extended-XYZ frames: columns species, pos (x, y, z; in 2D y = 0 and z is the height, in
/// 1D x = y = 0), velo, radius; the comment line carries the cell, Time, the cycle and the
/// plate position and velocity.
template <int Dim> class XyzWriter final : public TrajectoryWriter<Dim> {
  public:
    /// Writes to path.tmp until commit().
    XyzWriter(std::string path, TrajectoryInfo info);
    /// Continues a trajectory (a resumed run): the first keep_frames frames of path.tmp (an
    /// interrupted run's) or else of path (a finished run being extended) are kept, any
    /// later ones dropped, and new frames follow them. Throws InputError when the file is
    /// missing or holds fewer frames.
    XyzWriter(std::string path, TrajectoryInfo info, std::size_t keep_frames);
    void write(const Snapshot<Dim>& s, std::size_t cycle) override;
    void commit() override;
    [[nodiscard]] std::size_t frames() const override { return frames_; }

  private:
    std::string path_;
    std::ofstream out_;
    TrajectoryInfo info_;
    std::size_t frames_ = 0;
};

extern template class XyzWriter<1>;
extern template class XyzWriter<2>;
extern template class XyzWriter<3>;

} // namespace vibrobed
