#pragma once
// Scenario: the physical system, shared by both engines. Plain values;
// validate() checks every rule and throws InputError naming key, value and rule.
#include "vibrobed/core/error.hpp"
#include "vibrobed/scenario/box.hpp"
#include "vibrobed/scenario/contact_spec.hpp"
#include "vibrobed/scenario/particles.hpp"
#include "vibrobed/scenario/plate_drive.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace vibrobed {

/// The largest box width or height, in largest bead diameters (docs/reliability.md): far
/// beyond any bed (10^6 beads side by side), small enough that cell and row counts are
/// ordinary integers.
inline constexpr double max_box_extent_in_diameters = 1e7;

struct Scenario {
    /// Spatial dimension: 1 (a column of beads on the plate), 2 (the paper's box) or 3 (a
    /// box or a vertical cylinder).
    int dim = 2;
    /// Seed of every random stream (RngStream).
    std::uint64_t seed = 1;
    Particles particles;
    Box box;
    /// Magnitude g [m/s^2] of gravity, acting along -z (the paper's g = -9.81 m/s^2).
    double gravity = 9.81;
    PlateDrive drive;
    ContactSpec contact;

    /// Problems with this scenario, each an InputError naming key, value and rule (in the
    /// order of docs/scenario.md); empty when valid.
    [[nodiscard]] std::vector<InputError> problems() const;
    /// Throws the first of problems(), if any.
    void validate() const;

    /// Mass m = rho_s pi d^3 / 6 [kg] of a bead of diameter d [m].
    [[nodiscard]] double mass_of(double d) const;
    /// Smallest and largest possible diameter [m].
    [[nodiscard]] double min_diameter() const;
    [[nodiscard]] double max_diameter() const;
};

} // namespace vibrobed
