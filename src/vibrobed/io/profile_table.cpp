#include "vibrobed/io/profile_table.hpp"

#include "vibrobed/core/error.hpp"

#include <charconv>
#include <fmt/format.h>

namespace vibrobed {

namespace {

constexpr std::string_view kHeader4 = "h,rho,h_over_hcm,rho_over_rho0";
constexpr std::string_view kHeader7 = "h,rho,h_over_hcm,rho_over_rho0,T,T_h,T_z";

/// The mean of the temperatures of axes [first, last) of bin k, unknown if any is.
std::optional<double> mean_temperature(const DensityProfile& p, std::size_t k, int first,
                                       int last) {
    if (last <= first) return std::nullopt;
    double sum = 0.0;
    for (int a = first; a < last; ++a) {
        const auto t = p.temperature(k, a);
        if (!t) return std::nullopt;
        sum += *t;
    }
    return sum / (last - first);
}

} // namespace

ProfileTable profile_table(const Measurement& m) {
    ProfileTable t;
    const double hcm = m.com_height_phase0.mean;
    const int dim = m.profile.dimension();
    for (std::size_t k = 0; k < m.profile.bins(); ++k) {
        const double h = m.profile.bin_centre(k);
        const double rho = m.profile.density(k);
        t.h.push_back(h);
        t.rho.push_back(rho);
        t.h_over_hcm.push_back(hcm > 0 ? h / hcm : 0.0);
        t.rho_over_rho0.push_back(rho * hcm);
        t.T.push_back(mean_temperature(m.profile, k, 0, dim));
        t.T_h.push_back(mean_temperature(m.profile, k, 0, dim - 1));
        t.T_z.push_back(dim > 0 ? m.profile.temperature(k, dim - 1) : std::nullopt);
    }
    return t;
}

ProfileTable parse_profile_csv(std::string_view csv) {
    ProfileTable t;
    int columns = 0; // 0 until the header is read
    std::size_t lineno = 0;
    std::size_t pos = 0;
    while (pos < csv.size()) {
        const auto end = std::min(csv.find('\n', pos), csv.size());
        const std::string_view line = csv.substr(pos, end - pos);
        pos = end + 1;
        ++lineno;
        if (line.empty() || line.front() == '#') continue;
        if (columns == 0) {
            if (line == kHeader7) columns = 7;
            else if (line == kHeader4) columns = 4;
            else
                throw InputError(fmt::format("profile.csv line {}: expected the header {} "
                                             "(or {}, written before the temperatures)",
                                             lineno, kHeader7, kHeader4));
            continue;
        }
        std::optional<double> v[7];
        const char* p = line.data();
        const char* const e = line.data() + line.size();
        const auto bad = [&] {
            return InputError(fmt::format("profile.csv line {}: not {} comma-separated cells "
                                          "of the header {} (numbers; the temperatures may "
                                          "be empty)",
                                          lineno, columns, columns == 7 ? kHeader7 : kHeader4));
        };
        for (int k = 0; k < columns; ++k) {
            const bool last = k == columns - 1;
            const bool may_be_empty = k >= 4;
            if (may_be_empty && (p == e || *p == ',')) {
                // An empty cell: an unknown temperature.
            } else {
                double x = 0.0;
                const auto r = std::from_chars(p, e, x);
                if (r.ec != std::errc{}) throw bad();
                v[k] = x;
                p = r.ptr;
            }
            if (last ? p != e : (p == e || *p != ',')) throw bad();
            if (!last) ++p;
        }
        t.h.push_back(*v[0]);
        t.rho.push_back(*v[1]);
        t.h_over_hcm.push_back(*v[2]);
        t.rho_over_rho0.push_back(*v[3]);
        t.T.push_back(v[4]);
        t.T_h.push_back(v[5]);
        t.T_z.push_back(v[6]);
    }
    if (columns == 0)
        throw InputError(fmt::format("profile.csv: no header line {}", kHeader7));
    return t;
}

} // namespace vibrobed
