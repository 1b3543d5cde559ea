#pragma once
// Fifth-order Gear predictor-corrector for x'' = a(x, x') (paper section II.A, Ref. [25]).
//
// State per coordinate: the scaled derivatives r_k = dt^k/k! d^k x/dt^k, k = 0..5.
// Predictor: Taylor series (Pascal triangle). Corrector: with the acceleration a_c from the
// force at the predicted state, Delta = dt^2/2 a_c - r_2 and r_k += c_k Delta.
#include <algorithm>
#include <array>
#include <cstddef>

namespace vibrobed {

/// Corrector coefficients for a second-order equation with six values (q = 5), from
/// C. W. Gear, "Numerical initial value problems in ordinary differential equations"
/// (1971), as tabulated by Allen & Tildesley, Computer Simulation of Liquids (1987),
/// appendix E. c_0 = 3/16 is Gear's value for forces that depend on velocity (the
/// dashpot of Eq. 2); 3/20 would be the value for position-only forces.
inline constexpr std::array<double, 6> gear5_corrector = {
    3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0};

/// Predicts one coordinate's scaled derivatives r[0..5] forward by one step.
inline void gear5_predict(double& r0, double& r1, double& r2, double& r3, double& r4,
                          double r5) {
    r0 += r1 + r2 + r3 + r4 + r5;
    r1 += 2.0 * r2 + 3.0 * r3 + 4.0 * r4 + 5.0 * r5;
    r2 += 3.0 * r3 + 6.0 * r4 + 10.0 * r5;
    r3 += 4.0 * r4 + 10.0 * r5;
    r4 += 5.0 * r5;
}

/// Corrects one coordinate given Delta = dt^2/2 a_c - r_2 (a_c: corrected acceleration).
inline void gear5_correct(double& r0, double& r1, double& r2, double& r3, double& r4,
                          double& r5, double delta) {
    r0 += gear5_corrector[0] * delta;
    r1 += gear5_corrector[1] * delta;
    r2 += gear5_corrector[2] * delta;
    r3 += gear5_corrector[3] * delta;
    r4 += gear5_corrector[4] * delta;
    r5 += gear5_corrector[5] * delta;
}

} // namespace vibrobed

namespace vibrobed {

/// Predicts n coordinates stored as six separate arrays (vectorisable).
inline void gear5_predict_all(double* __restrict r0, double* __restrict r1,
                              double* __restrict r2, double* __restrict r3,
                              double* __restrict r4, const double* __restrict r5,
                              std::size_t n) {
    // Values are loaded into locals first: GCC vectorises this form, not the by-reference one.
    for (std::size_t m = 0; m < n; ++m) {
        const double a1 = r1[m], a2 = r2[m], a3 = r3[m], a4 = r4[m], a5 = r5[m];
        r0[m] += a1 + a2 + a3 + a4 + a5;
        r1[m] = a1 + 2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5;
        r2[m] = a2 + 3.0 * a3 + 6.0 * a4 + 10.0 * a5;
        r3[m] = a3 + 4.0 * a4 + 10.0 * a5;
        r4[m] = a4 + 5.0 * a5;
    }
}

/// Corrects n coordinates with accelerations acc [m/s^2] and step dt [s].
inline void gear5_correct_all(double* __restrict r0, double* __restrict r1,
                              double* __restrict r2, double* __restrict r3,
                              double* __restrict r4, double* __restrict r5,
                              const double* __restrict acc, double dt, std::size_t n) {
    const double h = 0.5 * dt * dt;
    constexpr auto c = gear5_corrector;
    for (std::size_t m = 0; m < n; ++m) {
        const double a2 = r2[m];
        const double delta = h * acc[m] - a2;
        r0[m] += c[0] * delta;
        r1[m] += c[1] * delta;
        r2[m] = a2 + c[2] * delta;
        r3[m] += c[3] * delta;
        r4[m] += c[4] * delta;
        r5[m] += c[5] * delta;
    }
}

} // namespace vibrobed

namespace vibrobed {

/// One fused Gear-5 pass over n coordinates whose arrays hold the prediction for the
/// current step: corrects it with the accelerations acc [m/s^2] found there and predicts
/// the next step in place. Fusing halves the memory traffic of separate corrector and
/// predictor passes; the corrected state is recovered on demand by gear5_unpredict.
/// Returns the largest |r0 - ref| over coordinates of the new prediction [m] (for the
/// neighbour-list rebuild test).
// finite-math-only and no-signed-zeros let GCC vectorise the max reduction; they change no
// arithmetic result for finite values. (clang has no per-function optimize attribute.)
#if defined(__clang__)
#define VIBROBED_GEAR5_REDUCTION_FLAGS
#else
#define VIBROBED_GEAR5_REDUCTION_FLAGS [[gnu::optimize("finite-math-only", "no-signed-zeros")]]
#endif
VIBROBED_GEAR5_REDUCTION_FLAGS inline double gear5_correct_predict_all(double* __restrict r0, double* __restrict r1,
                                        double* __restrict r2, double* __restrict r3,
                                        double* __restrict r4, double* __restrict r5,
                                        const double* __restrict acc, double dt,
                                        const double* __restrict ref, std::size_t n) {
    constexpr auto c = gear5_corrector;
    const double h = 0.5 * dt * dt;
    double max_d = 0.0;
    for (std::size_t m = 0; m < n; ++m) {
        const double delta = h * acc[m] - r2[m];
        const double a0 = r0[m] + c[0] * delta;
        const double a1 = r1[m] + c[1] * delta;
        const double a2 = r2[m] + c[2] * delta;
        const double a3 = r3[m] + c[3] * delta;
        const double a4 = r4[m] + c[4] * delta;
        const double a5 = r5[m] + c[5] * delta;
        const double p0 = a0 + a1 + a2 + a3 + a4 + a5;
        r0[m] = p0;
        r1[m] = a1 + 2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5;
        r2[m] = a2 + 3.0 * a3 + 6.0 * a4 + 10.0 * a5;
        r3[m] = a3 + 4.0 * a4 + 10.0 * a5;
        r4[m] = a4 + 5.0 * a5;
        r5[m] = a5;
        const double d = p0 - ref[m];
        const double ad = d < 0.0 ? -d : d;
        max_d = ad > max_d ? ad : max_d;
    }
    return max_d;
}

} // namespace vibrobed

namespace vibrobed {

/// Inverse of the predictor (the Taylor shift by -dt): from the scaled derivatives
/// predicted for t + dt, the corrected position x(t) [m] and scaled velocity dt x'(t) [m].
inline void gear5_unpredict(double r0, double r1, double r2, double r3, double r4, double r5,
                            double& x, double& dt_v) {
    x = r0 - r1 + r2 - r3 + r4 - r5;
    dt_v = r1 - 2.0 * r2 + 3.0 * r3 - 4.0 * r4 + 5.0 * r5;
}

} // namespace vibrobed

namespace vibrobed {

/// The fused Gear-5 pass for a rate whose integral is not needed (a bead's spin: its rotation
/// angle plays no role for spheres): w0..w4 are the scaled derivatives dt^k/k! d^k phi/dt^k
/// for k = 1..5 (w0 = dt omega), corrected with the angular accelerations acc [1/s^2] and
/// predicted for the next step, exactly as gear5_correct_predict_all does for r1..r5.
inline void gear5_correct_predict_rates(double* __restrict w0, double* __restrict w1,
                                        double* __restrict w2, double* __restrict w3,
                                        double* __restrict w4, const double* __restrict acc,
                                        double dt, std::size_t n) {
    constexpr auto c = gear5_corrector;
    const double h = 0.5 * dt * dt;
    for (std::size_t m = 0; m < n; ++m) {
        const double delta = h * acc[m] - w1[m];
        const double a1 = w0[m] + c[1] * delta;
        const double a2 = w1[m] + c[2] * delta;
        const double a3 = w2[m] + c[3] * delta;
        const double a4 = w3[m] + c[4] * delta;
        const double a5 = w4[m] + c[5] * delta;
        w0[m] = a1 + 2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5;
        w1[m] = a2 + 3.0 * a3 + 6.0 * a4 + 10.0 * a5;
        w2[m] = a3 + 4.0 * a4 + 10.0 * a5;
        w3[m] = a4 + 5.0 * a5;
        w4[m] = a5;
    }
}

/// Inverse predictor for a rate: dt omega(t) from the scaled derivatives predicted for t + dt.
inline double gear5_unpredict_rate(double w0, double w1, double w2, double w3, double w4) {
    return w0 - 2.0 * w1 + 3.0 * w2 - 4.0 * w3 + 5.0 * w4;
}

} // namespace vibrobed
