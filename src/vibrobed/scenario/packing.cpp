#include "vibrobed/scenario/packing.hpp"

#include "vibrobed/core/dimension.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/periodic_domain.hpp"
#include "vibrobed/core/rng.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <utility>

namespace vibrobed {
namespace {

constexpr double kSqrt3Half = 0.86602540378443864676;
/// Relative tolerance for lattice sites that touch a wall exactly (rounding only).
constexpr double kTouch = 1e-12;

std::string num(double v) { return number_text(v); }

// ---------------------------------------------------------------------------------------
// 1D and 2D close packing (2D: the builder of the paper's Eq. 14 bed, unchanged).

/// Beads per row of a triangular lattice of spacing a: even rows k, odd rows k or k-1.
struct RowLayout {
    std::size_t even = 0;
    std::size_t odd = 0;
};
RowLayout row_layout(const Scenario& s, double a) {
    auto k = static_cast<std::size_t>(std::floor(s.box.width / a * (1.0 + 1e-12)));
    // A box at least one bead wide but narrower than one grown spacing (play): one bead.
    if (k == 0) k = 1;
    if (s.box.periodic_sides()) return {k, k};
    return {k, k - 1};
}
/// Horizontal spacing of the 2D rows: a, or spread over the period with periodic sides.
double row_pitch_2d(const Scenario& s, double a) {
    return s.box.periodic_sides() ? s.box.width / static_cast<double>(row_layout(s, a).even) : a;
}

std::vector<Vec<2>> lattice_2d(const Scenario& s, std::size_t n, double a) {
    const RowLayout rows = row_layout(s, a);
    // Periodic sides: spread each row over the period so the seam looks like the bulk.
    const double pitch = row_pitch_2d(s, a);
    std::vector<Vec<2>> out;
    out.reserve(n);
    std::size_t placed = 0;
    for (std::size_t row = 0; placed < n; ++row) {
        const bool odd = (row % 2) == 1;
        const std::size_t in_row = odd ? rows.odd : rows.even;
        const double x0 = 0.5 * a + (odd ? 0.5 * pitch : 0.0);
        const double z = 0.5 * a + static_cast<double>(row) * kSqrt3Half * pitch;
        for (std::size_t c = 0; c < in_row && placed < n; ++c, ++placed) {
            Vec<2> r{};
            r[0] = x0 + static_cast<double>(c) * pitch;
            r.z() = z;
            out.push_back(r);
        }
    }
    return out;
}

/// Height of the dense 2D packing of n beads of spacing a (top of the last row), from the
/// mean row occupancy; the height scale of the random placement region.
double dense_height_2d(const Scenario& s, std::size_t n, double a) {
    const RowLayout rows = row_layout(s, a);
    const double per_two_rows = static_cast<double>(rows.even + rows.odd);
    const double nrows = std::ceil(2.0 * static_cast<double>(n) / per_two_rows);
    return a + (nrows - 1.0) * kSqrt3Half * a;
}

// ---------------------------------------------------------------------------------------
// 3D close-packed hexagonal layers.

using P2 = std::array<double, 2>;

/// One arrangement of hexagonal layers: sites origin + sigma_k + i e1 + j e2 with
/// e1 = (ax, 0), e2 = (delta, py) (delta = ax/2: the hexagonal layer; with periodic sides
/// and an odd number of rows a slightly sheared one), sigma_k = (k mod period) shift, cut by
/// the region. Coordinates are in the frame where the rows run along the first axis; `swap`
/// exchanges x and y on output.
struct HexLayers {
    enum class Region { walls, periodic, disc };
    Region region = Region::walls;
    double ax = 0.0, py = 0.0, delta = 0.0;
    P2 origin{}, shift{};
    std::size_t period = 2;
    bool swap = false;
    /// walls: centres in [lo, W - lo] x [lo, D - lo]; periodic: [0, W) x [0, D).
    double W = 0.0, D = 0.0, lo = 0.0;
    /// periodic: beads per row and rows per layer.
    std::size_t m = 0, rows = 0;
    /// disc: centre and radius of the disc of centres.
    P2 centre{};
    double rr = 0.0;

    /// The period W x D of a periodic layer (in the frame of the rows).
    [[nodiscard]] PeriodicDomain<2> domain() const {
        PeriodicDomain<2> d;
        d.periodic = {true, true};
        d.period = {W, D};
        return d;
    }

    [[nodiscard]] P2 layer_origin(std::size_t k) const {
        const double f = static_cast<double>(k % period);
        return {origin[0] + f * shift[0], origin[1] + f * shift[1]};
    }

    /// Horizontal sites of layer k, row by row.
    [[nodiscard]] std::vector<P2> sites(std::size_t k) const {
        const P2 o = layer_origin(k);
        std::vector<P2> out;
        auto emit = [&](double x, double y) { out.push_back(swap ? P2{y, x} : P2{x, y}); };
        if (region == Region::periodic) {
            const PeriodicDomain<2> dom = domain();
            for (std::size_t j = 0; j < rows; ++j) {
                const double y = dom.wrap(1, o[1] + static_cast<double>(j) * py);
                const double x0 = o[0] + static_cast<double>(j) * delta;
                for (std::size_t i = 0; i < m; ++i)
                    emit(dom.wrap(0, x0 + static_cast<double>(i) * ax), y);
            }
            return out;
        }
        double ylo = 0.0, yhi = 0.0;
        if (region == Region::walls) {
            ylo = lo;
            yhi = D - lo;
        } else {
            ylo = centre[1] - rr;
            yhi = centre[1] + rr;
        }
        const auto j0 = static_cast<long>(std::ceil((ylo - o[1]) / py - kTouch));
        const auto j1 = static_cast<long>(std::floor((yhi - o[1]) / py + kTouch));
        for (long j = j0; j <= j1; ++j) {
            const double y = o[1] + static_cast<double>(j) * py;
            const double x0 = o[0] + static_cast<double>(j) * delta;
            double xlo = lo, xhi = W - lo;
            if (region == Region::disc) {
                const double dy = y - centre[1];
                const double h2 = rr * rr - dy * dy;
                if (h2 < -2.0 * kTouch * rr * rr) continue;
                const double h = std::sqrt(std::max(0.0, h2));
                xlo = centre[0] - h;
                xhi = centre[0] + h;
            }
            const auto i0 = static_cast<long>(std::ceil((xlo - x0) / ax - kTouch));
            const auto i1 = static_cast<long>(std::floor((xhi - x0) / ax + kTouch));
            for (long i = i0; i <= i1; ++i) {
                const double x = x0 + static_cast<double>(i) * ax;
                if (region == Region::disc) {
                    const double dx = x - centre[0], dy = y - centre[1];
                    if (dx * dx + dy * dy > rr * rr * (1.0 + 2.0 * kTouch)) continue;
                }
                emit(x, y);
            }
        }
        return out;
    }

    [[nodiscard]] std::vector<std::size_t> period_counts() const {
        std::vector<std::size_t> c(period);
        for (std::size_t k = 0; k < period; ++k) c[k] = sites(k).size();
        return c;
    }
};

/// The densest of a few candidate arrangements: most beads in one stacking period, then in
/// the bottom layer; the first candidate wins ties.
HexLayers densest(const std::vector<HexLayers>& candidates) {
    std::size_t best = 0, best_total = 0, best_bottom = 0;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
        const auto counts = candidates[c].period_counts();
        std::size_t total = 0;
        for (auto v : counts) total += v;
        if (c == 0 || total > best_total || (total == best_total && counts[0] > best_bottom)) {
            best = c;
            best_total = total;
            best_bottom = counts[0];
        }
    }
    return candidates[best];
}

/// Rows of a periodic layer on the period W x D (rows along W): m = floor(W/a) beads per row
/// spread over W (ax = W/m >= a), and the largest number of rows N whose pitch py = D/N keeps
/// every pair of sites at least a apart. Row j is offset by j delta with delta = ax k/N,
/// k = ceil(N/2), so that after N rows the offset is a whole number of spacings and the seam
/// is exactly like the bulk: for even N the hexagonal layer (delta = ax/2), for odd N a
/// slightly sheared one. The next layer sits in the hollows, shift ((ax + delta)/3, py/3).
void periodic_rows(HexLayers& h, double a) {
    h.m = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(h.W / a * (1.0 + 1e-12))));
    h.ax = h.W / static_cast<double>(h.m);
    auto fits = [&](std::size_t n, double delta, double py) {
        // Rows dj apart (across the seam: n - dj) are min(dj, n - dj) py apart vertically and
        // offset by dj delta modulo ax horizontally; the same row repeats at distance ax.
        if (h.ax < a * (1.0 - 1e-12)) return false;
        for (std::size_t dj = 1; dj < n; ++dj) {
            const double dz = static_cast<double>(std::min(dj, n - dj)) * py;
            if (dz >= a) continue;
            double o = std::fmod(static_cast<double>(dj) * delta, h.ax);
            o = std::min(o, h.ax - o);
            if (o * o + dz * dz < a * a * (1.0 - 1e-12)) return false;
        }
        return true;
    };
    const auto nmax = static_cast<std::size_t>(std::floor(h.D / (0.5 * a) + 1e-12));
    h.rows = 1;
    for (std::size_t n = std::max<std::size_t>(nmax, 1); n >= 1; --n) {
        const double delta = h.ax * static_cast<double>((n + 1) / 2) / static_cast<double>(n);
        if (n == 1 || fits(n, delta, h.D / static_cast<double>(n))) {
            h.rows = n;
            break;
        }
    }
    h.py = h.D / static_cast<double>(h.rows);
    h.delta = h.rows == 1
                  ? 0.0
                  : h.ax * static_cast<double>((h.rows + 1) / 2) / static_cast<double>(h.rows);
    h.origin = {0.5 * h.ax, 0.5 * h.py};
    h.shift = {(h.ax + h.delta) / 3.0, h.py / 3.0};
    if (h.rows == 1) h.shift = {0.5 * h.ax, 0.5 * h.py};
}

/// The hexagonal layers of a 3D container for spacing a (see packing.hpp).
HexLayers hex_layers(const Scenario& s, double a) {
    const Box& b = s.box;
    const std::size_t period = s.particles.stacking == Stacking::fcc ? 3 : 2;
    const double p = kSqrt3Half * a;
    std::vector<HexLayers> cand;
    if (b.cylinder()) {
        HexLayers h;
        h.region = HexLayers::Region::disc;
        h.ax = a;
        h.py = p;
        h.delta = 0.5 * a;
        h.period = period;
        h.centre = {b.axis(), b.axis()};
        h.rr = std::max(0.0, b.radius - 0.5 * a);
        const P2 s1{0.5 * a, p / 3.0};
        // The axis on a site, on either kind of hollow, or on a bond midpoint of layer A (and
        // the bond midpoint's two translates by the layer shift, so that every pair of the
        // three sublattices of each set is a candidate for ABAB); the next layer in either
        // set of hollows.
        const P2 c = h.centre;
        const P2 bond{c[0] - 0.5 * a, c[1]};
        const std::array<P2, 6> origins{{{c[0], c[1]},
                                         {c[0] - s1[0], c[1] - s1[1]},
                                         {c[0] - 2.0 * s1[0], c[1] - 2.0 * s1[1]},
                                         {bond[0], bond[1]},
                                         {bond[0] + s1[0], bond[1] + s1[1]},
                                         {bond[0] + 2.0 * s1[0], bond[1] + 2.0 * s1[1]}}};
        for (const auto& o : origins)
            for (double sign : {1.0, 2.0}) {
                h.origin = o;
                h.shift = {sign * s1[0], sign * s1[1]};
                cand.push_back(h);
            }
        return densest(cand);
    }
    const double W0 = b.extent(0), D0 = b.extent(1);
    for (bool swap : {false, true}) {
        HexLayers h;
        h.period = period;
        h.swap = swap;
        h.W = swap ? D0 : W0;
        h.D = swap ? W0 : D0;
        if (b.periodic_sides()) {
            h.region = HexLayers::Region::periodic;
            periodic_rows(h, a);
            cand.push_back(h);
        } else {
            h.region = HexLayers::Region::walls;
            h.ax = a;
            h.py = p;
            h.delta = 0.5 * a;
            h.lo = 0.5 * a;
            h.origin = {0.5 * a, 0.5 * a};
            for (double sign : {1.0, 2.0}) {
                h.shift = {sign * 0.5 * a, sign * p / 3.0};
                cand.push_back(h);
            }
        }
    }
    return densest(cand);
}

/// Vertical distance h between the hexagonal layers: sqrt(2/3) a for the regular lattice.
/// With periodic sides (a stretched lattice) the smallest h for which no two layers overlap:
/// layers j apart (j = 1 .. period; j = period lie exactly above each other) need
/// (j h)^2 + d_j^2 >= a^2, d_j the smallest horizontal distance between their sites
/// (minimum image), so h = max_j sqrt(a^2 - d_j^2) / j.
double hex_pitch(const HexLayers& h, double a) {
    if (h.region != HexLayers::Region::periodic) return std::sqrt(2.0 / 3.0) * a;
    // Sites come out in the lab frame (x and y exchanged when the rows run along y).
    PeriodicDomain<2> dom = h.domain();
    if (h.swap) std::swap(dom.period[0], dom.period[1]);
    std::vector<std::vector<P2>> layer(h.period);
    for (std::size_t k = 0; k < h.period; ++k) layer[k] = h.sites(k);
    double pitch = 0.0;
    for (std::size_t j = 1; j <= h.period; ++j)
        for (std::size_t k = 0; k < h.period; ++k) {
            // Every site of a layer has the same surroundings, so one upper site suffices.
            const P2 u = layer[(k + j) % h.period].front();
            double d2 = a * a;
            for (const auto& l : layer[k]) {
                const Vec<2> dr = dom.minimum_image(Vec<2>{{u[0] - l[0], u[1] - l[1]}});
                d2 = std::min(d2, norm2(dr));
            }
            pitch = std::max(pitch, std::sqrt(a * a - d2) / static_cast<double>(j));
        }
    return pitch;
}

/// Spacing of the close packing: the largest diameter grown by the play.
double lattice_spacing(const Scenario& s, const PackingOptions& o) {
    return s.max_diameter() * (1.0 + o.play);
}

// ---------------------------------------------------------------------------------------
// Random sequential addition.

/// Bins of the random placement over the region's bounding box: cells at least one largest
/// diameter wide, so every bead that can overlap a trial position lies in the 3^Dim cells
/// around it (core/periodic_domain.hpp: the neighbour loop and the minimum image on
/// periodic axes).
template <int Dim> class PlacementGrid {
  public:
    PlacementGrid(const std::array<double, Dim>& lo, const std::array<double, Dim>& extent,
                  const std::array<bool, Dim>& periodic, double cell)
        : lo_(lo), ext_(extent) {
        std::size_t ncell = 1;
        for (int k = 0; k < Dim; ++k) {
            domain_.periodic[k] = periodic[k];
            domain_.period[k] = extent[k];
            nc_[k] = std::max(1, static_cast<int>(ext_[k] / cell));
            ncell *= static_cast<std::size_t>(nc_[k]);
        }
        bins_.resize(ncell);
    }

    void insert(std::size_t i, const Vec<Dim>& r) { bins_[flat(cell_of(r))].push_back(i); }

    /// Whether a bead of radius ri at r overlaps any inserted bead j (centre distance below
    /// ri + d_j/2).
    [[nodiscard]] bool overlaps(const Vec<Dim>& r, double ri, const std::vector<Vec<Dim>>& pos,
                                const std::vector<double>& diameter) const {
        bool hit = false;
        auto visit = [&](const std::array<int, Dim>& nb, const Vec<Dim>&) {
            if (hit) return;
            for (std::size_t j : bins_[flat(nb)]) {
                const Vec<Dim> dr = domain_.minimum_image(r - pos[j]);
                const double dmin = ri + 0.5 * diameter[j];
                if (norm2(dr) < dmin * dmin) {
                    hit = true;
                    return;
                }
            }
        };
        domain_.for_each_neighbour_cell(cell_of(r), nc_, visit);
        return hit;
    }

  private:
    [[nodiscard]] std::array<int, Dim> cell_of(const Vec<Dim>& r) const {
        std::array<int, Dim> ci{};
        for (int k = 0; k < Dim; ++k) {
            const auto c =
                static_cast<long>((r[k] - lo_[k]) / ext_[k] * static_cast<double>(nc_[k]));
            ci[k] = static_cast<int>(std::clamp<long>(c, 0, nc_[k] - 1));
        }
        return ci;
    }
    [[nodiscard]] std::size_t flat(const std::array<int, Dim>& ci) const {
        std::size_t f = 0;
        for (int k = Dim - 1; k >= 0; --k)
            f = f * static_cast<std::size_t>(nc_[k]) + static_cast<std::size_t>(ci[k]);
        return f;
    }
    std::array<double, Dim> lo_, ext_;
    PeriodicDomain<Dim> domain_;
    std::array<int, Dim> nc_{};
    std::vector<std::vector<std::size_t>> bins_;
};

/// Height of the dense packing of n beads (top of the last layer) [m], the height scale of
/// the random placement region.
template <int Dim> double dense_height(const Scenario& s, std::size_t n) {
    const double a = s.max_diameter();
    if constexpr (Dim == 2) {
        return dense_height_2d(s, n, a);
    } else {
        const LatticeLayers l = lattice_layers<Dim>(s);
        return a + static_cast<double>(l.layers_for(n) - 1) * l.pitch;
    }
}

} // namespace

std::size_t LatticeLayers::count_below(std::size_t layers) const {
    std::size_t per_period = 0;
    for (auto c : period_counts) per_period += c;
    const std::size_t P = period_counts.size();
    std::size_t n = layers / P * per_period;
    for (std::size_t k = 0; k < layers % P; ++k) n += period_counts[k];
    return n;
}

std::size_t LatticeLayers::layers_for(std::size_t n) const {
    std::size_t per_period = 0;
    for (auto c : period_counts) per_period += c;
    if (n == 0) return 0;
    if (per_period == 0) return std::numeric_limits<std::size_t>::max();
    const std::size_t P = period_counts.size();
    std::size_t layers = (n - 1) / per_period * P;
    std::size_t placed = layers / P * per_period;
    while (placed < n) placed += count(layers++);
    return layers;
}

template <int Dim> LatticeLayers lattice_layers(const Scenario& s, const PackingOptions& o) {
    const double a = lattice_spacing(s, o);
    LatticeLayers l;
    l.bottom = 0.5 * a;
    if constexpr (Dim == 1) {
        l.period_counts = {1};
        l.pitch = a;
    } else if constexpr (Dim == 2) {
        const RowLayout rows = row_layout(s, a);
        l.period_counts = {rows.even, rows.odd};
        l.pitch = kSqrt3Half * row_pitch_2d(s, a);
    } else {
        const HexLayers h = hex_layers(s, a);
        l.period_counts = h.period_counts();
        l.pitch = hex_pitch(h, a);
    }
    return l;
}

std::size_t lattice_capacity(const Scenario& s, const PackingOptions& o) {
    if (s.box.open_top()) return std::numeric_limits<std::size_t>::max();
    const double a = lattice_spacing(s, o);
    const double h = s.box.height;
    if (h < a) return 0;
    return with_dimension(s.dim, [&](auto d) {
        const LatticeLayers l = lattice_layers<decltype(d)::value>(s, o);
        const auto layers = static_cast<std::size_t>(std::floor((h - a) / l.pitch + 1e-12)) + 1;
        return l.count_below(layers);
    });
}

template <int Dim>
std::vector<Vec<Dim>> lattice_packing(const Scenario& s, std::size_t n, const PackingOptions& o) {
    if (!s.box.open_top()) {
        Scenario sd = s;
        sd.dim = Dim;
        const std::size_t cap = lattice_capacity(sd, o);
        if (n > cap)
            throw InputError("particles.count", number_text(n),
                             fmt::format("more beads than fit in the box (at most {} in the "
                                         "close packing below the {} at {} m)",
                                         cap, s.box.has_lid() ? "lid" : "vertical period",
                                         s.box.height));
    }
    const double a = lattice_spacing(s, o);
    if constexpr (Dim == 1) {
        std::vector<Vec<1>> out(n);
        for (std::size_t k = 0; k < n; ++k) out[k].z() = 0.5 * a + static_cast<double>(k) * a;
        return out;
    } else if constexpr (Dim == 2) {
        return lattice_2d(s, n, a);
    } else {
        const HexLayers h = hex_layers(s, a);
        const double pitch = hex_pitch(h, a);
        std::vector<std::vector<P2>> period(h.period);
        std::size_t per_period = 0;
        for (std::size_t k = 0; k < h.period; ++k) {
            period[k] = h.sites(k);
            per_period += period[k].size();
        }
        // Only a box narrower than the grown spacing d_max (1 + play) holds no site.
        if (n > 0 && per_period == 0)
            throw InputError(
                "box.width", num(s.box.extent(0)),
                fmt::format("too narrow for the close packing of spacing {} m", num(a)));
        std::vector<Vec<3>> out;
        out.reserve(n);
        for (std::size_t k = 0; out.size() < n; ++k) {
            const auto& layer = period[k % h.period];
            const double z = 0.5 * a + static_cast<double>(k) * pitch;
            for (std::size_t i = 0; i < layer.size() && out.size() < n; ++i)
                out.push_back(Vec<3>{{layer[i][0], layer[i][1], z}});
        }
        return out;
    }
}

template <int Dim>
std::vector<Vec<Dim>> random_packing(const Scenario& s, const std::vector<double>& diameter) {
    const std::size_t n = diameter.size();
    const Box& b = s.box;
    const double z_hi =
        b.open_top() ? s.particles.random_height_factor * dense_height<Dim>(s, n) : b.height;
    std::array<double, Dim> lo{}, ext{};
    std::array<bool, Dim> periodic{};
    for (int k = 0; k < Dim - 1; ++k) {
        ext[k] = b.extent(k);
        periodic[k] = b.periodic_sides();
    }
    ext[Dim - 1] = z_hi;
    periodic[Dim - 1] = b.periodic_vertical();
    PlacementGrid<Dim> grid(lo, ext, periodic, s.max_diameter());

    Rng rng(s.seed, RngStream::initial_positions);
    const std::size_t max_attempts = 2000 * n + 100000;
    std::size_t attempts = 0;
    std::vector<Vec<Dim>> pos;
    pos.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double ri = 0.5 * diameter[i];
        Vec<Dim> r{};
        while (true) {
            if (++attempts > max_attempts)
                throw InputError(
                    "particles.count", number_text(n),
                    fmt::format("random placement could not fit the beads in the region ({} m "
                                "wide, {} m high); use fewer beads, a larger "
                                "random_height_factor or initial = \"lattice\"",
                                num(b.extent(0)), num(z_hi)));
            if (Dim == 3 && b.cylinder()) {
                // Uniform in the disc of centres rho <= R - r_i (rejection from its square).
                const double c = b.axis(), rr = b.radius - ri;
                const double x = rng.uniform(c - rr, c + rr);
                const double y = rng.uniform(c - rr, c + rr);
                if ((x - c) * (x - c) + (y - c) * (y - c) > rr * rr) continue;
                r[0] = x;
                r[Dim - 2] = y;
            } else {
                for (int k = 0; k < Dim - 1; ++k)
                    r[k] = periodic[k] ? rng.uniform(0.0, ext[k]) : rng.uniform(ri, ext[k] - ri);
            }
            r.z() = periodic[Dim - 1] ? rng.uniform(0.0, z_hi) : rng.uniform(ri, z_hi - ri);
            if (!grid.overlaps(r, ri, pos, diameter)) break;
        }
        grid.insert(i, r);
        pos.push_back(r);
    }
    return pos;
}

#define VIBROBED_PACKING(D)                                                                        \
    template LatticeLayers lattice_layers<D>(const Scenario&, const PackingOptions&);              \
    template std::vector<Vec<D>> lattice_packing<D>(const Scenario&, std::size_t,                  \
                                                    const PackingOptions&);                        \
    template std::vector<Vec<D>> random_packing<D>(const Scenario&, const std::vector<double>&);
VIBROBED_PACKING(1)
VIBROBED_PACKING(2)
VIBROBED_PACKING(3)
#undef VIBROBED_PACKING

} // namespace vibrobed
