#pragma once
// H5MD 1.1 trajectory (HDF5 for molecular data; de Buyl, Colberg & Höfling, Comput. Phys.
// Commun. 185, 1546 (2014)): DIR/trajectory.h5, readable by h5py, MDAnalysis (3D) and any
// HDF5 tool. Layout and units in docs/FORMATS.md.
#include "vibrobed/io/trajectory.hpp"

#include <memory>
#include <string>

namespace vibrobed {

namespace detail {
struct H5mdFile; // the HDF5 handles (hdf5.h stays out of this header)
}

/// Writes particles/all/{position, velocity, spin, diameter} (time-dependent H5MD elements
/// sharing one step and time), particles/all/mass, the box, observables/{h_cm,
/// plate_position, plate_velocity, kinetic_energy, potential_energy} at every frame, the
/// resolved scenario as an attribute of parameters/, and the h5md metadata. Positions have
/// the data's dimension D (2 in 2D). The file is built as path.tmp and renamed by commit().
template <int Dim> class H5mdWriter final : public TrajectoryWriter<Dim> {
  public:
    H5mdWriter(std::string path, const TrajectoryInfo& info);
    ~H5mdWriter() override;
    H5mdWriter(const H5mdWriter&) = delete;
    H5mdWriter& operator=(const H5mdWriter&) = delete;
    void write(const Snapshot<Dim>& s, std::size_t cycle) override;
    void commit() override;
    [[nodiscard]] std::size_t frames() const override { return frames_; }

  private:
    std::string path_;
    TrajectoryInfo info_;
    std::unique_ptr<detail::H5mdFile> file_;
    std::size_t frames_ = 0;
};

extern template class H5mdWriter<1>;
extern template class H5mdWriter<2>;
extern template class H5mdWriter<3>;

} // namespace vibrobed
