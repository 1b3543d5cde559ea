#pragma once
// Vec<Dim>: a small fixed-size vector of doubles. The last component is the vertical
// axis z (gravity points along -z); components 0..Dim-2 are horizontal. Dim = 1 is the
// vertical column of beads (z only), 2 the paper's (x, z) plane, 3 space (x, y, z).
//
// Spin<Dim>: the angular velocity of a bead [1/s]. In 3D the vector (wx, wy, wz); in 2D one
// component, the rotation in the (x, z) plane, positive counter-clockwise when viewed with
// x to the right and z up (the angular-velocity vector is omega (e_x x e_z) = -omega e_y of
// the 3D frame); in 1D none (beads in a column cannot roll).
#include <array>
#include <cmath>
#include <cstddef>

namespace vibrobed {

template <int Dim> struct Vec {
    static_assert(Dim >= 1 && Dim <= 3, "vibrobed supports 1D, 2D and 3D");
    static constexpr int dim = Dim;
    std::array<double, Dim> c{};

    constexpr double& operator[](std::size_t k) { return c[k]; }
    constexpr double operator[](std::size_t k) const { return c[k]; }
    /// Vertical component (height) [m or m/s].
    constexpr double& z() { return c[Dim - 1]; }
    constexpr double z() const { return c[Dim - 1]; }

    constexpr Vec& operator+=(const Vec& o) {
        for (int k = 0; k < Dim; ++k) c[k] += o.c[k];
        return *this;
    }
    constexpr Vec& operator-=(const Vec& o) {
        for (int k = 0; k < Dim; ++k) c[k] -= o.c[k];
        return *this;
    }
    constexpr Vec& operator*=(double s) {
        for (int k = 0; k < Dim; ++k) c[k] *= s;
        return *this;
    }
    friend constexpr Vec operator+(Vec a, const Vec& b) { return a += b; }
    friend constexpr Vec operator-(Vec a, const Vec& b) { return a -= b; }
    friend constexpr Vec operator*(Vec a, double s) { return a *= s; }
    friend constexpr Vec operator*(double s, Vec a) { return a *= s; }
    friend constexpr Vec operator-(Vec a) { return a *= -1.0; }
    friend constexpr bool operator==(const Vec&, const Vec&) = default;
};

template <int Dim> constexpr double dot(const Vec<Dim>& a, const Vec<Dim>& b) {
    double s = 0.0;
    for (int k = 0; k < Dim; ++k) s += a[k] * b[k];
    return s;
}
template <int Dim> constexpr double norm2(const Vec<Dim>& a) { return dot(a, a); }
template <int Dim> inline double norm(const Vec<Dim>& a) { return std::sqrt(dot(a, a)); }

/// Unit vector along the vertical axis.
template <int Dim> constexpr Vec<Dim> unit_z() {
    Vec<Dim> v{};
    v.z() = 1.0;
    return v;
}

/// Number of angular-velocity components of a bead in Dim dimensions: 0, 1 or 3.
template <int Dim> inline constexpr int spin_components = Dim == 3 ? 3 : Dim - 1;

/// Angular velocity [1/s] (or angular momentum, torque) of one bead; see the file comment.
template <int Dim> using Spin = std::array<double, spin_components<Dim>>;

/// w x a [m/s for w in 1/s, a in m]: the velocity of a point at offset a from the centre of
/// a bead spinning with w. 2D: w (-a_z, a_x) (counter-clockwise rotation); 1D: zero.
template <int Dim> constexpr Vec<Dim> spin_cross(const Spin<Dim>& w, const Vec<Dim>& a) {
    Vec<Dim> out{};
    if constexpr (Dim == 2) {
        out[0] = -w[0] * a[1];
        out[1] = w[0] * a[0];
    } else if constexpr (Dim == 3) {
        out[0] = w[1] * a[2] - w[2] * a[1];
        out[1] = w[2] * a[0] - w[0] * a[2];
        out[2] = w[0] * a[1] - w[1] * a[0];
    }
    return out;
}

/// The torque a x F [N m] of a force F [N] acting at offset a [m] from the centre, in the
/// Spin<Dim> representation (2D: a_x F_z - a_z F_x; 1D: none).
template <int Dim> constexpr Spin<Dim> lever_torque(const Vec<Dim>& a, const Vec<Dim>& f) {
    Spin<Dim> t{};
    if constexpr (Dim == 2) {
        t[0] = a[0] * f[1] - a[1] * f[0];
    } else if constexpr (Dim == 3) {
        t[0] = a[1] * f[2] - a[2] * f[1];
        t[1] = a[2] * f[0] - a[0] * f[2];
        t[2] = a[0] * f[1] - a[1] * f[0];
    }
    return t;
}

/// |w|^2 [1/s^2] of a spin.
template <int Dim> constexpr double spin_norm2(const Spin<Dim>& w) {
    double s = 0.0;
    for (double c : w) s += c * c;
    return s;
}

} // namespace vibrobed
