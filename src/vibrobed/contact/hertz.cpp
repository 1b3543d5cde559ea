#include "vibrobed/contact/hertz.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

namespace vibrobed {
namespace {

struct State {
    double x; ///< xi
    double v; ///< xi'
};

/// xi'' for xi >= 0 (the contact law is only defined while the beads overlap; for the
/// Runge-Kutta stages that step a little below 0 at the end the force is continued as 0).
double accel(const State& s, double alpha) {
    if (s.x <= 0.0) return 0.0;
    return -s.x * std::sqrt(s.x) - alpha * std::sqrt(std::sqrt(s.x)) * s.v;
}

State rk4(const State& s, double h, double alpha) {
    const State k1{s.v, accel(s, alpha)};
    const State m1{s.x + 0.5 * h * k1.x, s.v + 0.5 * h * k1.v};
    const State k2{m1.v, accel(m1, alpha)};
    const State m2{s.x + 0.5 * h * k2.x, s.v + 0.5 * h * k2.v};
    const State k3{m2.v, accel(m2, alpha)};
    const State m3{s.x + h * k3.x, s.v + h * k3.v};
    const State k4{m3.v, accel(m3, alpha)};
    return {s.x + h / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
            s.v + h / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v)};
}

} // namespace

HertzCollision hertz_collision(double alpha) {
    if (!(alpha >= 0.0 && std::isfinite(alpha)))
        throw std::invalid_argument("hertz_collision: alpha must be finite and >= 0");
    constexpr double h = 1e-4;
    HertzCollision out;
    out.damping = alpha;
    State s{0.0, 1.0};
    double t = 0.0;
    double xmax = 0.0;
    // The overlap returns to 0 after tau_c ~ 3; an overdamped contact (the bead does not
    // come back out) ends when it stops, with restitution 0.
    for (long step = 0; step < 50'000'000L; ++step) {
        const State n = rk4(s, h, alpha);
        if (n.x > xmax) {
            // Peak: the zero of xi' between the two points, by linear interpolation.
            xmax = n.x;
            if (n.v <= 0.0 && s.v > 0.0) {
                const double f = s.v / (s.v - n.v);
                // Cubic Hermite through (0, s) and (h, n) evaluated at f h.
                const double h00 = 2 * f * f * f - 3 * f * f + 1, h10 = f * f * f - 2 * f * f + f;
                const double h01 = -2 * f * f * f + 3 * f * f, h11 = f * f * f - f * f;
                xmax = std::max(xmax, h00 * s.x + h10 * h * s.v + h01 * n.x + h11 * h * n.v);
            }
        } else if (s.v > 0.0 && n.v <= 0.0) {
            const double f = s.v / (s.v - n.v);
            const double h00 = 2 * f * f * f - 3 * f * f + 1, h10 = f * f * f - 2 * f * f + f;
            const double h01 = -2 * f * f * f + 3 * f * f, h11 = f * f * f - f * f;
            xmax = std::max(xmax, h00 * s.x + h10 * h * s.v + h01 * n.x + h11 * h * n.v);
        }
        if (n.x <= 0.0 && t > 0.0) {
            // End of contact between t and t + h: the root of the cubic Hermite interpolant
            // of xi, by bisection; the velocity there from its derivative.
            auto herm = [&](double f) {
                const double h00 = 2 * f * f * f - 3 * f * f + 1, h10 = f * f * f - 2 * f * f + f;
                const double h01 = -2 * f * f * f + 3 * f * f, h11 = f * f * f - f * f;
                return h00 * s.x + h10 * h * s.v + h01 * n.x + h11 * h * n.v;
            };
            auto dherm = [&](double f) {
                const double d00 = 6 * f * f - 6 * f, d10 = 3 * f * f - 4 * f + 1;
                const double d01 = -6 * f * f + 6 * f, d11 = 3 * f * f - 2 * f;
                return (d00 * s.x + d01 * n.x) / h + d10 * s.v + d11 * n.v;
            };
            double lo = 0.0, hi = 1.0;
            for (int it = 0; it < 60; ++it) {
                const double mid = 0.5 * (lo + hi);
                (herm(mid) > 0.0 ? lo : hi) = mid;
            }
            const double f = 0.5 * (lo + hi);
            out.contact_time = t + f * h;
            out.restitution = -dherm(f);
            out.max_overlap = xmax;
            return out;
        }
        if (n.v >= 0.0 && n.v < 1e-12 && n.x > 0.0 && t > 1.0) {
            // Overdamped: the overlap creeps back without the bead leaving.
            out.contact_time = std::numeric_limits<double>::infinity();
            out.restitution = 0.0;
            out.max_overlap = xmax;
            return out;
        }
        s = n;
        t += h;
    }
    out.contact_time = std::numeric_limits<double>::infinity();
    out.restitution = 0.0;
    out.max_overlap = xmax;
    return out;
}

HertzCollision hertz_collision_for_restitution(double restitution) {
    if (!(restitution > 0.0 && restitution <= 1.0))
        throw std::invalid_argument("hertz_collision_for_restitution: eps must be in (0, 1]");
    if (restitution == 1.0) return hertz_collision(0.0);
    // Calibrations are repeated for every run of a sweep: keep them.
    static std::mutex mutex;
    static std::map<double, HertzCollision> cache;
    {
        const std::lock_guard lock(mutex);
        if (auto it = cache.find(restitution); it != cache.end()) return it->second;
    }
    // eps(alpha) decreases from 1 at alpha = 0: bracket, then the Illinois variant of
    // regula falsi on f(alpha) = eps(alpha) - eps (superlinear, never leaves the bracket).
    double lo = 0.0, hi = 0.125;
    double f_lo = 1.0 - restitution;
    double f_hi = hertz_collision(hi).restitution - restitution;
    while (f_hi > 0.0) {
        lo = hi;
        f_lo = f_hi;
        hi *= 2.0;
        if (hi > 1e6) throw std::invalid_argument("hertz_collision_for_restitution: eps too small");
        f_hi = hertz_collision(hi).restitution - restitution;
    }
    HertzCollision best = hertz_collision(hi);
    int side = 0;
    for (int it = 0; it < 100; ++it) {
        const double a = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        const HertzCollision h = hertz_collision(a);
        const double f = h.restitution - restitution;
        best = h;
        if (std::abs(f) < 1e-13 || hi - lo < 1e-14 * hi) break;
        if (f > 0.0) {
            lo = a;
            f_lo = f;
            if (side == -1) f_hi *= 0.5;
            side = -1;
        } else {
            hi = a;
            f_hi = f;
            if (side == +1) f_lo *= 0.5;
            side = +1;
        }
    }
    const std::lock_guard lock(mutex);
    cache.emplace(restitution, best);
    return best;
}

} // namespace vibrobed
