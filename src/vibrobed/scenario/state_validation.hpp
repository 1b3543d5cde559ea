#pragma once
// One validation of an initial state for both engines, before anything runs or is written:
// non-finite values, beads larger than the box, beads outside the side walls, below the
// plate, above the lid (or far above an open top), outside a periodic cell, and beads
// overlapping each other. Each boundary has its own function, so a new boundary (a
// cylinder wall) adds one function and one call.
//
// The soft-sphere MD tolerates overlaps up to md_overlap_tolerance of a diameter (so that
// the final state of an MD run, whose contacts are compressed, can seed another run); the
// hard-sphere ED allows only rounding (ed_overlap_tolerance).
#include "vibrobed/scenario/initial_state.hpp"
#include "vibrobed/scenario/scenario.hpp"

#include <string>

namespace vibrobed {

/// Largest overlap MD accepts in an initial state, as a fraction of the diameter (of the
/// smaller bead of a pair; of the bead for a wall, the plate or the lid): 0.1. Steady MD
/// beds reach peak overlaps of a few percent of d0 (docs/validation.md: 5.8% at
/// t_c = 7e-5 s), so a final state always passes; the engine breaks down at 0.5.
inline constexpr double md_overlap_tolerance = 0.1;

/// Largest overlap ED accepts: rounding, 1e-9 of the diameter (the ED engine's own test).
inline constexpr double ed_overlap_tolerance = 1e-9;

/// How a state is checked and named in messages.
struct StateCheck {
    /// Largest overlap, as a fraction of a diameter (md_ or ed_overlap_tolerance).
    double overlap_tolerance = ed_overlap_tolerance;
    /// The key and value errors name: particles.initial and the file path (or "lattice").
    std::string key = "particles.initial";
    std::string value;
    /// "MD" or "ED", for messages.
    std::string engine;
    /// The state comes from a file: messages give the data row of each bead.
    bool from_file = false;
};

/// Checks state against the scenario's box at t = 0 (plate at z0(0) = 0). Throws the first
/// problem as InputError(check.key, check.value, "bead 7 (row 7 of the file): ...").
template <int Dim> void validate_initial_state(const Scenario& scenario,
                                               const ParticleState<Dim>& state,
                                               const StateCheck& check);

extern template void validate_initial_state<1>(const Scenario&, const ParticleState<1>&,
                                               const StateCheck&);
extern template void validate_initial_state<2>(const Scenario&, const ParticleState<2>&,
                                               const StateCheck&);
extern template void validate_initial_state<3>(const Scenario&, const ParticleState<3>&,
                                               const StateCheck&);

} // namespace vibrobed
