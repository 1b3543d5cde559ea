#pragma once
// Options of the event-driven engine (scenario keys [ed]). docs/ed.md explains each.
#include "vibrobed/core/error.hpp"
#include "vibrobed/scenario/contact_spec.hpp"

#include <cmath>
#include <fmt/format.h>
#include <optional>
#include <string>
#include <vector>

namespace vibrobed {

struct EdOptions {
    /// Apply the TC model (Luding & McNamara 1998): a collision of a bead within
    /// contact.contact_time of its previous collision is elastic. Needs contact_time > 0.
    bool tc_model = true;
    /// Lower end of the TC window as a fraction of t_c (dimensionless, in [0, 1)): a
    /// collision that follows the bead's previous one by less than tc_min_interval * t_c
    /// keeps its restitution; only collisions in [tc_min_interval * t_c, t_c) are made
    /// elastic. 0 is the TC model as published. Why: in a multi-bead contact that ED cannot
    /// resolve, e.g. a row of beads touching wall to wall as in the lattice start with
    /// L = 13 d0, the published rule makes every collision elastic and the row passes
    /// momentum back and forth at an unbounded rate (measured: 1e8 events in the first
    /// 2e-11 s); dissipating those collisions lets the jam decay. A collapsing sequence
    /// (intervals shrinking by a factor ~eps per collision) cannot jump over the window as
    /// long as tc_min_interval < min(eps, eps_w); larger values are reduced to
    /// 0.9 min(eps, eps_w). On the paper's bed (alpha = 4 and 10) 0.01 and 0.5 give the
    /// same h_cm within 1% (docs/ed.md).
    double tc_min_interval = 0.5;
    /// Safety net: stop with SimulationError when the events per bead per plate cycle
    /// exceed this (dimensionless); 0 = no limit. Counted cumulatively from t = 0, and per
    /// second of simulated time instead of per cycle when the plate does not move. >= 0.
    double max_events_per_bead_per_cycle = 1e6;
    /// Resting speed v_rest [m/s]: a bead leaves every plate collision with a speed
    /// relative to the plate of at least v_rest, u = max(eps_w |v|, v_rest). This keeps a
    /// bead resting on the plate (static plate, alpha < 1) from an infinite sequence of
    /// zero-velocity contacts; it hops at heights ~ v_rest^2 / (2 g). 0 = automatic:
    /// g_ref t_c / 2 (a hop then lasts about t_c, the TC-model time scale), at least
    /// 1e-5 sqrt(g_ref d0), with g_ref = g, or A0 omega^2 when g = 0. >= 0.
    double resting_speed = 0.0;
    /// Height [m] above the lowest plate position covered by regular cells when the top is
    /// open; beads above it share one row of unbounded "overflow" cells. 0 = automatic
    /// (docs/ed.md). >= 0.
    double grid_height = 0.0;
    /// Warn in EngineStats::warnings when the TC model fired in more than this fraction of
    /// all collisions (dimensionless, in [0, 1]): ED is then outside its regime of validity
    /// (binary, well-separated collisions).
    double tc_warning_fraction = 0.01;
    /// Tangential restitution beta0 of bead-bead collisions (dimensionless, in [-1, 1]):
    /// with contact.friction = mu > 0 the sticking value of Walton's rule, with mu = 0 the
    /// constant tangential restitution beta; -1 (the default) is smooth (the paper's beads).
    double tangential_restitution = -1.0;
    /// The same for bead-wall and bead-plate collisions; not given = tangential_restitution.
    std::optional<double> wall_tangential_restitution;

    [[nodiscard]] double wall_tangential_restitution_value() const {
        return wall_tangential_restitution.value_or(tangential_restitution);
    }

    /// Range rules of every option, and for an ED run the rule that friction needs a
    /// tangential restitution above -1 (the one place they are checked); empty when valid.
    /// ed_run: the run uses the ED engine (else only the ranges are checked).
    [[nodiscard]] std::vector<InputError> problems(const ContactSpec& contact, bool ed_run) const;
};

inline std::vector<InputError> EdOptions::problems(const ContactSpec& contact, bool ed_run) const {
    std::vector<InputError> out;
    auto bad = [&](const char* key, double v, const char* rule) {
        out.emplace_back(std::string("ed.") + key, number_text(v), rule);
    };
    if (!(tc_min_interval >= 0.0 && tc_min_interval < 1.0))
        bad("tc_min_interval", tc_min_interval, "must be in [0, 1) (fraction of t_c)");
    // (a limit below one event per bead and cycle stops every run at its first event)
    if (!((max_events_per_bead_per_cycle >= 1.0 || max_events_per_bead_per_cycle == 0.0) &&
          std::isfinite(max_events_per_bead_per_cycle)))
        bad("max_events_per_bead_per_cycle", max_events_per_bead_per_cycle,
            "must be 0 (no limit) or finite and >= 1");
    if (!(resting_speed >= 0.0 && std::isfinite(resting_speed)))
        bad("resting_speed", resting_speed, "must be >= 0 [m/s] and finite (0 = automatic)");
    if (!(grid_height >= 0.0 && std::isfinite(grid_height)))
        bad("grid_height", grid_height, "must be >= 0 [m] and finite (0 = automatic)");
    if (!(tc_warning_fraction >= 0.0 && tc_warning_fraction <= 1.0) ||
        std::signbit(tc_warning_fraction))
        bad("tc_warning_fraction", tc_warning_fraction, "must be in [0, 1]");
    if (!(tangential_restitution >= -1.0 && tangential_restitution <= 1.0))
        bad("tangential_restitution", tangential_restitution, "must be in [-1, 1] (beta0; -1 = smooth)");
    if (wall_tangential_restitution &&
        !(*wall_tangential_restitution >= -1.0 && *wall_tangential_restitution <= 1.0))
        bad("wall_tangential_restitution", *wall_tangential_restitution,
            "must be in [-1, 1] (beta0 of walls and plate; -1 = smooth)");
    // Walton's rule with beta0 = -1 is smooth: the friction would be silently ignored.
    auto walton = [&](double mu, const char* mu_key, double beta0, const char* beta_key) {
        if (ed_run && mu > 0.0 && beta0 == -1.0)
            out.emplace_back(beta_key, "-1",
                             fmt::format("must be > -1 with {} = {} > 0 in an ED run: with "
                                         "friction the ED uses Walton's rule, whose sticking "
                                         "tangential restitution beta0 = -1 would be smooth and "
                                         "ignore the friction (MD runs ignore the ed keys)",
                                         mu_key, mu));
    };
    walton(contact.friction, "contact.friction", tangential_restitution,
           "ed.tangential_restitution");
    walton(contact.wall_friction_value(), "contact.wall_friction",
           wall_tangential_restitution_value(),
           wall_tangential_restitution ? "ed.wall_tangential_restitution"
                                       : "ed.tangential_restitution");
    return out;
}

} // namespace vibrobed
