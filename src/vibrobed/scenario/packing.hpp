#pragma once
// Packings: the positions of the initial state (paper section II.C: "a regular close-packing
// arrangement at the bottom of the container" or "particles randomly positioned inside a
// space several times higher than the height corresponding to dense packing"), in 1D, 2D
// and 3D, for boxes with walls or periodic sides and for vertical cylinders.
//
// Close packing ("lattice"), built for spacing a = d_max (1 + play), d_max the largest
// diameter:
//  * 1D: a column of touching beads on the plate, z_k = a/2 + k a.
//  * 2D: the paper's triangular packing: rows at z = a/2 + k (sqrt(3)/2) a alternating
//    floor(L/a) and floor(L/a) - 1 beads between walls (touching the left wall, odd rows
//    shifted by a/2), or floor(L/a) beads spread over the period L with periodic sides.
//  * 3D: close-packed hexagonal layers (spacing a in a row, rows sqrt(3)/2 a apart) at
//    heights a/2 + k sqrt(2/3) a, each layer in the hollows of the one below, stacked ABAB
//    (HCP, the default) or ABC (FCC); Particles::stacking. Box with walls: the lowest layer
//    touches the walls at x = 0 and y = 0; the rows run along x or along y, whichever holds
//    more beads in one stacking period. Periodic sides: floor(W/a) beads per row spread over
//    the period W and the largest even number of rows that fits the period D (the rows then
//    repeat across the seam exactly as in the bulk), the layer pitch lowered until the layers
//    touch. Cylinder: the hexagonal layers cut by the circle of centres rho <= R - a/2, with
//    a lattice site, a hollow or a bond midpoint of one of the layers on the axis, whichever
//    holds most beads in one stacking period (ties: the larger bottom layer). LatticeLayers
//    gives the count per layer.
//  Layers are filled from the bottom; the last one is filled row by row.
//
// Random sequential addition ("random"): beads are placed one after another at uniformly
// random non-overlapping positions (inside the walls, the cylinder, the lid; anywhere in a
// periodic direction) in a region random_height_factor dense heights high (open top) or the
// whole box (lid or periodic top), from RngStream::initial_positions.
#include "vibrobed/core/vec.hpp"
#include "vibrobed/scenario/scenario.hpp"

#include <cstddef>
#include <limits>
#include <vector>

namespace vibrobed {

/// Options of the packing builders that depend on the engine, not on the physical system.
struct PackingOptions {
    /// Relative play p of the lattice (dimensionless, >= 0): the lattice is built for the
    /// spacing a = d_max (1 + p), so beads that would touch (each other, a wall or the plate)
    /// are separated by gaps of about p d_max. 0 (touching beads) for MD; ed_lattice_play for
    /// ED, where touching rows of an elastic lattice make simultaneous collisions at t = 0.
    /// In a box commensurate with the lattice (L/d_max an integer) the grown spacing leaves
    /// one bead fewer in each full row. The random placement ignores it.
    double play = 0.0;
};

/// The play of the ED lattice: spacing grown by 1e-9 relative (gaps of 1e-9 d_max, far above
/// rounding and far below any physical length).
inline constexpr double ed_lattice_play = 1e-9;

/// The layers of the close packing of a scenario: the beads per layer repeat with the
/// stacking period, the layers are `pitch` apart, the lowest at height `bottom`.
struct LatticeLayers {
    /// Beads in each layer of one stacking period, bottom first (1D: {1}; 2D: the two row
    /// kinds; 3D: A, B for HCP, A, B, C for FCC).
    std::vector<std::size_t> period_counts;
    /// Height z of the centres of the lowest layer [m] (a/2).
    double bottom = 0.0;
    /// Vertical distance between layers [m]: a (1D), sqrt(3)/2 a (2D walls), sqrt(2/3) a (3D
    /// walls and cylinder); lower with periodic sides where the layer is stretched.
    double pitch = 0.0;

    /// Beads in layer k (0 = bottom).
    [[nodiscard]] std::size_t count(std::size_t k) const {
        return period_counts[k % period_counts.size()];
    }
    /// Beads in the lowest `layers` layers.
    [[nodiscard]] std::size_t count_below(std::size_t layers) const;
    /// Number of layers needed for n beads (the last possibly partial).
    [[nodiscard]] std::size_t layers_for(std::size_t n) const;
};

/// Layers of the close packing of the scenario's container in Dim dimensions (Dim is the
/// geometry; Scenario::dim is not consulted, so a 3D packing of a square box can be built
/// from a scenario that gives only a width).
template <int Dim> [[nodiscard]] LatticeLayers lattice_layers(const Scenario& scenario,
                                                              const PackingOptions& options = {});

/// Centres [m] of the first n beads of the close packing (see the file comment), layer by
/// layer from the bottom. Throws InputError when they do not fit under a lid or in the
/// vertical period.
template <int Dim> [[nodiscard]] std::vector<Vec<Dim>>
lattice_packing(const Scenario& scenario, std::size_t n, const PackingOptions& options = {});

/// Centres [m] of beads with the given diameters [m] by random sequential addition (see the
/// file comment). Throws InputError when the attempts run out (the region is too full).
template <int Dim> [[nodiscard]] std::vector<Vec<Dim>>
random_packing(const Scenario& scenario, const std::vector<double>& diameters);

/// Number of beads the close packing holds below a lid or in the vertical period (the
/// capacity check for boxes with a lid or a periodic top); SIZE_MAX with an open top.
/// Dispatches on Scenario::dim.
[[nodiscard]] std::size_t lattice_capacity(const Scenario& scenario,
                                           const PackingOptions& options = {});

} // namespace vibrobed
