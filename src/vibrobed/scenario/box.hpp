#pragma once
// Box: the container (paper section II: width L, open at the top, lateral walls or periodic),
// in 1D (a column, no side boundary), 2D (the paper's box of width L) and 3D (a rectangular
// box of width x depth, or a vertical cylinder of radius R).
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/periodic_domain.hpp"

#include <cmath>
#include <numbers>
#include <vector>

namespace vibrobed {

/// Lateral boundary: fixed vertical walls of infinite mass, or periodic repetition (in 3D
/// along both horizontal directions).
enum class SideBoundary { walls, periodic };
/// Bottom boundary: the driven plate z0(t) (Eq. 3), or periodic (free gas).
enum class BottomBoundary { plate, periodic };
/// Top boundary: open (paper), a fixed lid, or periodic (free gas; needs a periodic bottom).
enum class TopBoundary { open, wall, periodic };
/// Horizontal cross-section of a 3D container: a rectangle, or a circle (a vertical cylinder
/// whose curved wall has infinite mass).
enum class BoxShape { box, cylinder };

struct Box {
    // The first five fields are those of the 2D box, in their original order (aggregate
    // initialisers {width, sides, bottom, top, height} stay valid); the 3D fields follow.

    /// Width L [m] along x: the paper's L in 2D, the x extent of a 3D box. 0 for a cylinder
    /// and for the 1D column.
    double width = 0.0;
    SideBoundary sides = SideBoundary::walls;
    BottomBoundary bottom = BottomBoundary::plate;
    TopBoundary top = TopBoundary::open;
    /// Height H [m] from the plate's mean position z = 0 to the lid (or the vertical
    /// period); unused (0) when the top is open.
    double height = 0.0;
    /// Rectangular box or vertical cylinder (the cylinder only in 3D).
    BoxShape shape = BoxShape::box;
    /// Depth [m] along y of a 3D box; 0 means "equal to width" (a square floor). Always 0 in
    /// 1D and 2D and for a cylinder.
    double depth = 0.0;
    /// Radius R [m] of a vertical cylinder (3D). Its axis is the vertical line x = y = R, so
    /// that the beads lie in the bounding box [0, 2R] x [0, 2R], as in a box of width 2R.
    double radius = 0.0;

    [[nodiscard]] bool periodic_sides() const {
        return shape == BoxShape::box && sides == SideBoundary::periodic;
    }
    [[nodiscard]] bool periodic_vertical() const { return bottom == BottomBoundary::periodic; }
    [[nodiscard]] bool has_plate() const { return bottom == BottomBoundary::plate; }
    [[nodiscard]] bool has_lid() const { return top == TopBoundary::wall; }
    [[nodiscard]] bool open_top() const { return top == TopBoundary::open; }
    [[nodiscard]] bool cylinder() const { return shape == BoxShape::cylinder; }

    /// Depth [m] of a 3D box along y: `depth`, or `width` when depth is 0 (square floor).
    [[nodiscard]] double depth_or_width() const { return depth > 0.0 ? depth : width; }
    /// Horizontal extent [m] along axis k (0 = x, 1 = y): width or depth of a box, the
    /// diameter 2R of a cylinder (its bounding box). In 2D only k = 0 is meaningful.
    [[nodiscard]] double extent(int k) const {
        if (cylinder()) return 2.0 * radius;
        return k == 0 ? width : depth_or_width();
    }
    /// Floor area [m^2] of a 3D container: width x depth, or pi R^2.
    [[nodiscard]] double floor_area() const {
        if (cylinder()) return std::numbers::pi * radius * radius;
        return width * depth_or_width();
    }
    /// Horizontal coordinate [m] of the cylinder axis, the same along x and y (x = y = R).
    [[nodiscard]] double axis() const { return radius; }
};

/// The box's periodic axes in Dim dimensions (the last axis vertical): the horizontal axes
/// with periodic sides, period their extent; the vertical axis with a periodic bottom and
/// top, period the height H.
template <int Dim> [[nodiscard]] PeriodicDomain<Dim> periodic_domain(const Box& box) {
    PeriodicDomain<Dim> d;
    for (int k = 0; k < Dim; ++k) {
        const bool vertical = k == Dim - 1;
        d.periodic[k] = vertical ? box.periodic_vertical() : box.periodic_sides();
        d.period[k] = vertical ? box.height : box.extent(k);
    }
    return d;
}

/// Problems with the container of a scenario in `dim` dimensions (1, 2 or 3) holding beads
/// whose largest diameter is max_diameter [m]; each names the key, the value and the rule.
/// 1D: the column has no box (every field at its default). 2D: width >= one bead, no depth,
/// radius or cylinder. 3D box: width and depth >= one bead. 3D cylinder: radius with
/// 2R >= one bead, no width, depth or periodic sides. Every dimension: a periodic top and a
/// periodic bottom go together; a height (>= one bead) exactly when the top is not open.
[[nodiscard]] std::vector<InputError> box_problems(const Box& box, int dim, double max_diameter);

} // namespace vibrobed
