#pragma once
// Initial particle state built from a Scenario (paper section II.C).
#include "vibrobed/core/vec.hpp"
#include "vibrobed/scenario/packing.hpp"
#include "vibrobed/scenario/scenario.hpp"

#include <cstddef>
#include <vector>

namespace vibrobed {

/// Positions [m], velocities [m/s], angular velocities [1/s], diameters [m] and masses [kg]
/// of every bead.
template <int Dim> struct ParticleState {
    std::vector<Vec<Dim>> position;
    std::vector<Vec<Dim>> velocity;
    /// Angular velocities (core/vec.hpp: Spin<Dim>); empty means all zero.
    std::vector<Spin<Dim>> spin;
    std::vector<double> diameter;
    std::vector<double> mass;
    [[nodiscard]] std::size_t size() const { return position.size(); }
    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("position", s.position);
        f("velocity", s.velocity);
        f("spin", s.spin);
        f("diameter", s.diameter);
        f("mass", s.mass);
    }
};

/// Builds the initial state: diameters from RngStream::diameters, positions from the
/// placement recipe (lattice: the close packing resting on the plate, random: random
/// sequential addition; scenario/packing.hpp describes both in 1D, 2D and 3D; file: CSV),
/// velocities zero or Gaussian with the given RMS speed and zero mean. `options` are the
/// engine's packing options (the ED lattice's play). Throws InputError when the beads do not
/// fit.
template <int Dim>
ParticleState<Dim> build_initial_state(const Scenario& scenario,
                                       const PackingOptions& options = {});

/// Reads a CSV of x,z,vx,vz,diameter rows (2D; a header line is allowed).
ParticleState<2> read_initial_csv(const std::string& path, const Scenario& scenario);

} // namespace vibrobed
