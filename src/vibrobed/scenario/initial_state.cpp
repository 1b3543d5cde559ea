#include "vibrobed/scenario/initial_state.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace vibrobed {
namespace {

std::vector<double> draw_diameters(const Scenario& s, std::size_t n) {
    std::vector<double> d(n, s.particles.diameter);
    if (s.particles.polydispersity > 0.0) {
        Rng rng(s.seed, RngStream::diameters);
        for (auto& di : d) di = rng.uniform(s.min_diameter(), s.max_diameter());
    }
    return d;
}

template <int Dim> void set_velocities(const Scenario& s, ParticleState<Dim>& st) {
    const std::size_t n = st.size();
    if (st.velocity.size() != n) st.velocity.assign(n, Vec<Dim>{});
    if (s.particles.initial_velocity == InitialVelocity::zero) {
        if (s.particles.initial != InitialPlacement::file) st.velocity.assign(n, Vec<Dim>{});
        return;
    }
    Rng rng(s.seed, RngStream::initial_velocities);
    Vec<Dim> mean{};
    for (auto& v : st.velocity) {
        for (int k = 0; k < Dim; ++k) v[k] = rng.normal();
        mean += v;
    }
    mean *= 1.0 / static_cast<double>(n);
    double v2 = 0.0;
    for (auto& v : st.velocity) {
        if (n > 1) v -= mean;
        v2 += norm2(v);
    }
    const double scale = v2 > 0.0 ? s.particles.initial_speed / std::sqrt(v2 / static_cast<double>(n)) : 0.0;
    for (auto& v : st.velocity) v *= scale;
}

} // namespace

template <int Dim>
ParticleState<Dim> build_initial_state(const Scenario& s, const PackingOptions& options) {
    ParticleState<Dim> st;
    if (s.particles.initial == InitialPlacement::file)
        throw std::invalid_argument("build_initial_state: a state CSV is read with "
                                    "read_state_csv (io/state_csv.hpp), not built");
    st.diameter = draw_diameters(s, s.particles.count);
    st.position = s.particles.initial == InitialPlacement::lattice
                      ? lattice_packing<Dim>(s, s.particles.count, options)
                      : random_packing<Dim>(s, st.diameter);
    complete_initial_state(s, st);
    return st;
}

template <int Dim> void complete_initial_state(const Scenario& s, ParticleState<Dim>& st) {
    st.mass.resize(st.size());
    for (std::size_t i = 0; i < st.size(); ++i) st.mass[i] = s.mass_of(st.diameter[i]);
    set_velocities(s, st);
}

template ParticleState<1> build_initial_state<1>(const Scenario&, const PackingOptions&);
template ParticleState<2> build_initial_state<2>(const Scenario&, const PackingOptions&);
template ParticleState<3> build_initial_state<3>(const Scenario&, const PackingOptions&);
template void complete_initial_state<1>(const Scenario&, ParticleState<1>&);
template void complete_initial_state<2>(const Scenario&, ParticleState<2>&);
template void complete_initial_state<3>(const Scenario&, ParticleState<3>&);

} // namespace vibrobed
