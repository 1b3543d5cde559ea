#pragma once
// The resting height h_cm0 and the beads per layer n_b of Eq. 14 in every dimension, and the
// 1D column's law, Eq. 4. h_cm0 is a property of the container's floor and of N, not of the
// initial state actually chosen: the centre of mass of N beads of diameter d0 in the densest
// layered packing on that floor, layers of n_b beads (an areal measure, not an integer) at
// heights d0/2 + k c d0, the last layer partial. Derivations: docs/physics.md, "3D and 1D".
//
//   1D column:      n_b = 1,                                c = 1
//   2D, width L:    n_b = L/d0 - 1/2 (walls), L/d0 (periodic), c = sqrt(3)/2   (Eq. 14)
//   3D box W x D:   n_b = (W - d0/2)(D - lambda d0) / A1 with the rows along the shorter
//                   side (the larger of the two orientations), lambda = 1 - sqrt(3)/4,
//                   walls; n_b = W D / A1 periodic;                 c = sqrt(2/3)
//   3D cylinder R:  n_b = pi (R - d0/2)^2 / A1,                     c = sqrt(2/3)
//   A1 = sqrt(3) d0^2 / 2, the floor area per bead of a hexagonal layer.
//
// This header depends on core only (as all of observe); floor_of() reads any Box-like type.
#include "vibrobed/observe/com_height.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vibrobed {

/// The floor a bed rests on, as seen by Eq. 14 and by X.
enum class FloorShape {
    column,    ///< 1D: a column of beads, one per layer
    line,      ///< 2D: a line of width L (the paper's box)
    rectangle, ///< 3D box: width x depth
    disc,      ///< 3D vertical cylinder: a disc of radius R
};

struct Floor {
    FloorShape shape = FloorShape::line;
    /// Width L [m] (line) or x extent W [m] (rectangle).
    double width = 0.0;
    /// y extent D [m] of a rectangle.
    double depth = 0.0;
    /// Radius R [m] of a disc.
    double radius = 0.0;
    /// Periodic sides (line, rectangle) instead of walls.
    bool periodic = false;
};

/// The floor of a container in `dim` dimensions. BoxLike is scenario/box.hpp's Box (taken as
/// a template parameter so that observe does not depend on scenario): it needs width,
/// radius, cylinder(), depth_or_width() and periodic_sides().
template <class BoxLike> Floor floor_of(const BoxLike& box, int dim) {
    if (dim == 1) return {FloorShape::column};
    if (dim == 2) return {FloorShape::line, box.width, 0.0, 0.0, box.periodic_sides()};
    if (box.cylinder()) return {FloorShape::disc, 0.0, 0.0, box.radius, false};
    return {FloorShape::rectangle, box.width, box.depth_or_width(), 0.0, box.periodic_sides()};
}

/// Floor area per bead of a close-packed hexagonal layer, A1 = sqrt(3) d0^2 / 2 [m^2].
inline double hexagonal_area_per_bead(double d0) { return std::sqrt(3.0) * d0 * d0 / 2.0; }

/// The floor's measure A [m^(D-1)]: 1 for the column (dimensionless), the width L [m] of a
/// line, the area W D or pi R^2 [m^2] of a rectangle or disc.
inline double floor_measure(const Floor& f) {
    switch (f.shape) {
    case FloorShape::column: return 1.0;
    case FloorShape::line: return f.width;
    case FloorShape::rectangle: return f.width * f.depth;
    case FloorShape::disc: return std::numbers::pi * f.radius * f.radius;
    }
    return 1.0;
}

/// Beads one layer of the floor holds without losses at walls (dimensionless): 1 (column),
/// L/d0 (line), A/A1 (rectangle, disc). A size scale (the runner's first profile range),
/// not n_b.
inline double layer_capacity(const Floor& f, double d0) {
    switch (f.shape) {
    case FloorShape::column: return 1.0;
    case FloorShape::line: return f.width / d0;
    case FloorShape::rectangle:
    case FloorShape::disc: return floor_measure(f) / hexagonal_area_per_bead(d0);
    }
    return 1.0;
}

/// Loss lambda d0 in the direction across the rows of a hexagonal layer between two walls
/// parallel to the rows (dimensionless lambda = 1 - sqrt(3)/4): in the densest stacking (ABAB)
/// a layer touching both walls holds (D - d0)/p + 1 rows, p = sqrt(3) d0/2, the layer in its
/// hollows one row fewer; their mean is (D - lambda d0)/p.
inline constexpr double kParallelWallLoss = 1.0 - 0.43301270189221932338; // 1 - sqrt(3)/4

/// n_b (dimensionless) on a rectangular floor W x D [m] for beads of diameter d0 [m]: the
/// floor area corrected at the walls over A1. Walls: (W - d0/2)(D - lambda d0)/A1 with the
/// rows along the shorter side (walls across the rows lose d0/4 each, as in 2D's L/d0 - 1/2;
/// walls along the rows lose lambda d0/2 each); periodic: W D / A1.
inline double beads_per_layer_rectangle(double width, double depth, double d0, bool periodic) {
    const double a1 = hexagonal_area_per_bead(d0);
    if (periodic) return width * depth / a1;
    const double lo = std::min(width, depth), hi = std::max(width, depth);
    return (lo - 0.5 * d0) * (hi - kParallelWallLoss * d0) / a1;
}

/// n_b (dimensionless) on the disc floor of a cylinder of radius R [m]: pi (R - d0/2)^2 / A1,
/// the mean number of sites of a hexagonal layer with centres inside the disc of radius
/// R - d0/2, averaged over the layer's position (exact for any lattice: the mean count of
/// lattice points in a region is its area over the area per point).
inline double beads_per_layer_disc(double radius, double d0) {
    const double r = radius - 0.5 * d0;
    return std::numbers::pi * r * r / hexagonal_area_per_bead(d0);
}

/// n_b (dimensionless) on any floor; 2D is exactly beads_per_layer (Eq. 14).
inline double beads_per_layer(const Floor& f, double d0) {
    switch (f.shape) {
    case FloorShape::column: return 1.0;
    case FloorShape::line: return beads_per_layer(f.width, d0, f.periodic);
    case FloorShape::rectangle: return beads_per_layer_rectangle(f.width, f.depth, d0, f.periodic);
    case FloorShape::disc: return beads_per_layer_disc(f.radius, d0);
    }
    return 0.0;
}

/// Layer pitch in units of d0 (dimensionless): 1 (column), sqrt(3)/2 (triangular rows),
/// sqrt(2/3) (close-packed hexagonal layers, FCC and HCP alike).
inline double layer_pitch_ratio(FloorShape shape) {
    switch (shape) {
    case FloorShape::column: return 1.0;
    case FloorShape::line: return std::sqrt(3.0) / 2.0;
    case FloorShape::rectangle:
    case FloorShape::disc: return std::sqrt(2.0 / 3.0);
    }
    return 0.0;
}

/// Centre-of-mass height [m] of N beads of diameter d0 [m] in layers of n_b beads at heights
/// d0/2 + k c d0 (k = 0, 1, ...), the generalisation of Eq. 14:
///   h = n_b d0/(2N) [(1 - c) n_h + c n_h^2] + n_0 d0/(2N) [1 + 2 c n_h],
/// n_h = entier(N/n_b) full layers, n_0 = N - n_h n_b in the last. With c = sqrt(3)/2 this is
/// Eq. 14; equivalently h = d0/2 + (c d0/N) sum_{K>=1} max(0, N - K n_b).
inline double layered_com_height(double n, double n_b, double d0, double c) {
    const double n_h = std::floor(n / n_b);
    const double n_0 = n - n_h * n_b;
    return n_b * d0 / (2.0 * n) * ((1.0 - c) * n_h + c * n_h * n_h) +
           n_0 * d0 / (2.0 * n) * (1.0 + 2.0 * c * n_h);
}

/// h_cm0 [m] of N beads of diameter d0 [m] on a floor: Eq. 14 in 2D (bit for bit
/// resting_com_height), layered_com_height with n_b = beads_per_layer(f, d0) and the floor's
/// layer pitch otherwise (1D: N d0 / 2).
inline double resting_com_height(const Floor& f, double n, double d0) {
    const double n_b = beads_per_layer(f, d0);
    if (f.shape == FloorShape::line) return resting_com_height(n, n_b, d0);
    return layered_com_height(n, n_b, d0, layer_pitch_ratio(f.shape));
}

/// Eq. 4, the 1D column's rise (refs. 23-24 of the paper): h_cm - h_cm0 [m] ~ 4/(3g)
/// (A0 omega)^2 / X for plate speed A0 omega [m/s], gravity g [m/s^2] and X = N(1 - epsilon)
/// (dimensionless; N dissipative contacts, the plate's among them), valid for X < 0.1.
inline double column_rise(double plate_speed, double dissipation, double g) {
    return 4.0 / (3.0 * g) * plate_speed * plate_speed / dissipation;
}

} // namespace vibrobed
