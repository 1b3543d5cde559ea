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

/// Builds the initial state of a packing: diameters from RngStream::diameters, positions
/// from the placement recipe (lattice: the close packing resting on the plate, random: random
/// sequential addition; scenario/packing.hpp describes both in 1D, 2D and 3D), velocities
/// zero or Gaussian with the given RMS speed and zero mean. A state CSV
/// (InitialPlacement::file) is read by io/state_csv.hpp instead (std::invalid_argument
/// here). `options` are the engine's packing options (the ED lattice's play). Throws
/// InputError when the beads do not fit.
template <int Dim>
ParticleState<Dim> build_initial_state(const Scenario& scenario,
                                       const PackingOptions& options = {});

/// Completes a state with positions, velocities and diameters (a packing, or a state CSV):
/// masses from the density, and with initial_velocity = "random" Gaussian velocities that
/// replace the given ones (with "zero", a packing's velocities are zero and a file's are
/// kept).
template <int Dim> void complete_initial_state(const Scenario& scenario, ParticleState<Dim>& state);

} // namespace vibrobed
