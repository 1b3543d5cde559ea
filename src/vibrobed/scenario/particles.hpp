#pragma once
// Particles: how many beads, their sizes and material, and how they start.
#include <cstddef>
#include <string>

namespace vibrobed {

/// How initial positions are made (paper section II.C).
enum class InitialPlacement {
    lattice, ///< close packing resting on the plate (the state of Eq. 14 and its 1D/3D analogues)
    random,  ///< random non-overlapping positions in a region several dense heights high
    file,    ///< read from a CSV file (x,z,vx,vz,diameter in 2D)
};
enum class InitialVelocity { zero, random };
/// Stacking of the close-packed hexagonal layers of the 3D lattice (scenario/packing.hpp):
/// ABAB (hexagonal close packing) or ABC (face-centred cubic). Both have the same layer
/// pitch sqrt(2/3) d, hence the same heights; they differ in how many beads fit at walls.
enum class Stacking { hcp, fcc };

struct Particles {
    /// Number of beads N (dimensionless). For InitialPlacement::file it is the file's count.
    std::size_t count = 0;
    /// Mean diameter d0 [m].
    double diameter = 1e-3;
    /// Polydispersity w (dimensionless): diameters uniform in [d0(1 - w/2), d0(1 + w/2)].
    double polydispersity = 0.0;
    /// Material density rho_s [kg/m^3]. Beads are spheres moving in a plane (2D) or in
    /// space (3D); the mass is m = rho_s pi d^3 / 6 in both cases.
    double density = 7850.0;
    InitialPlacement initial = InitialPlacement::lattice;
    /// CSV path for InitialPlacement::file (relative paths are relative to the scenario file).
    std::string initial_file;
    /// Height of the random placement region in units of the dense-packing height
    /// (dimensionless, >= 1).
    double random_height_factor = 4.0;
    InitialVelocity initial_velocity = InitialVelocity::zero;
    /// RMS speed sqrt(<v^2>) [m/s] of random initial velocities.
    double initial_speed = 0.0;
    /// Layer stacking of the 3D lattice (ignored in 1D and 2D). HCP by default: it is the
    /// densest layered packing between walls and in a cylinder (docs/physics.md).
    Stacking stacking = Stacking::hcp;
    /// Inertia factor q (dimensionless, in (0, 1]): moment of inertia I = q m r^2. 2/5 for
    /// solid spheres (the paper's beads are spheres moving in a plane), 1/2 for disks.
    double inertia_factor = 0.4;
};

} // namespace vibrobed
