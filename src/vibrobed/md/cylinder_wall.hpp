#pragma once
// Contact geometry of a soft bead with the curved wall of a vertical cylinder (MD). The wall
// is treated as the plane tangent to it at the contact point, the usual approximation for a
// bead much smaller than the cylinder (the overlap region of a sphere of radius r with the
// inside of a cylinder of radius R differs from that with the tangent plane at relative
// order r/R): the contact law then sees a planar wall with overlap delta and normal n, as
// for the side walls and the plate (infinite mass, MdEngine's wall spring and dashpot).
//
// Frame: the cylinder's axis is the vertical line x = y = axis (scenario Box: axis = R).
#include "vibrobed/core/vec.hpp"

#include <cmath>

namespace vibrobed {

struct CylinderWallContact {
    /// Overlap delta = r - (R - |rho|) [m] of the bead with the wall; > 0 in contact.
    double overlap = 0.0;
    /// Unit normal pushing the bead off the wall, -rho/|rho| (horizontal, towards the axis);
    /// zero for a bead on the axis (which touches nothing: r < R).
    Vec<3> normal{};
    /// Contact point on the wall [m]: the wall point nearest the centre, at the bead's height.
    Vec<3> point{};
};

/// The contact of a bead of radius r [m] centred at position [m] with the wall of a cylinder
/// of radius R [m] whose axis is at x = y = axis [m]. The force of a normal contact law
/// F(delta, v_n) acts along `normal`, with v_n = v . normal the bead's velocity along it
/// (the wall does not move).
[[nodiscard]] inline CylinderWallContact cylinder_wall_contact(const Vec<3>& position, double r,
                                                               double axis, double R) {
    CylinderWallContact c;
    const double x = position[0] - axis, y = position[1] - axis;
    const double rho = std::hypot(x, y);
    c.overlap = r - (R - rho);
    c.point = position;
    if (!(rho > 0.0)) return c;
    c.normal[0] = -x / rho;
    c.normal[1] = -y / rho;
    c.point[0] = axis + R * x / rho;
    c.point[1] = axis + R * y / rho;
    return c;
}

} // namespace vibrobed
