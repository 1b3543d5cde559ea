#pragma once
// Snapshot: the engine-neutral picture of the system at one instant. Observables are
// functions of a Snapshot and never know which engine produced it (docs/ARCHITECTURE.md).
#include "vibrobed/core/vec.hpp"

#include <variant>
#include <vector>

namespace vibrobed {

template <int Dim> struct Snapshot {
    /// Time t [s].
    double time = 0.0;
    /// Centres [m], lab frame, z = 0 at the plate's mean position.
    std::vector<Vec<Dim>> position;
    /// Velocities [m/s].
    std::vector<Vec<Dim>> velocity;
    /// Angular velocities [1/s] (core/vec.hpp: Spin<Dim>); empty when the engine does not
    /// track rotation.
    std::vector<Spin<Dim>> spin;
    /// Moments of inertia I = q m r^2 [kg m^2]; empty when spin is.
    std::vector<double> inertia;
    /// Diameters [m].
    std::vector<double> diameter;
    /// Masses [kg].
    std::vector<double> mass;
    /// Plate height z0(t) [m] and velocity [m/s] (0 without a plate).
    double plate_position = 0.0;
    double plate_velocity = 0.0;
    /// Energy stored in the springs of open contacts [J] (MD; 0 in ED).
    double elastic_energy = 0.0;

    [[nodiscard]] std::size_t size() const { return position.size(); }
};

/// A snapshot of any dimension: what dimension-neutral code (the runner's results, frame
/// callbacks, trajectory writers chosen at run time) passes around. The runner turns the
/// scenario's dimension into the template argument once (core/dimension.hpp).
using AnySnapshot = std::variant<Snapshot<1>, Snapshot<2>, Snapshot<3>>;

} // namespace vibrobed
