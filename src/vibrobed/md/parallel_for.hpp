#pragma once
// parallel_for: a loop over [0, n) shared among `threads` OpenMP threads (static schedule),
// or a plain loop, without entering the OpenMP runtime, when threads <= 1 (the engine's
// single-thread path costs what it did before threads existed).
#include <cstddef>

namespace vibrobed {

template <class F> void parallel_for(std::size_t threads, std::size_t n, F&& f) {
    if (threads <= 1 || n <= 1) {
        for (std::size_t i = 0; i < n; ++i) f(i);
        return;
    }
    const auto nl = static_cast<long>(n);
#pragma omp parallel for num_threads(static_cast<int>(threads)) schedule(static)
    for (long i = 0; i < nl; ++i) f(static_cast<std::size_t>(i));
}

/// The same with a dynamic schedule, one index at a time (uneven work per index).
template <class F> void parallel_for_dynamic(std::size_t threads, std::size_t n, F&& f) {
    if (threads <= 1 || n <= 1) {
        for (std::size_t i = 0; i < n; ++i) f(i);
        return;
    }
    const auto nl = static_cast<long>(n);
#pragma omp parallel for num_threads(static_cast<int>(threads)) schedule(dynamic, 1)
    for (long i = 0; i < nl; ++i) f(static_cast<std::size_t>(i));
}

} // namespace vibrobed
