#include "vibrobed/io/profile_table.hpp"

#include "vibrobed/core/error.hpp"

#include <charconv>
#include <fmt/format.h>

namespace vibrobed {

ProfileTable profile_table(const Measurement& m) {
    ProfileTable t;
    const double hcm = m.com_height_phase0.mean;
    for (std::size_t k = 0; k < m.profile.bins(); ++k) {
        const double h = m.profile.bin_centre(k);
        const double rho = m.profile.density(k);
        t.h.push_back(h);
        t.rho.push_back(rho);
        t.h_over_hcm.push_back(hcm > 0 ? h / hcm : 0.0);
        t.rho_over_rho0.push_back(rho * hcm);
    }
    return t;
}

ProfileTable parse_profile_csv(std::string_view csv) {
    ProfileTable t;
    bool header = false;
    std::size_t lineno = 0;
    std::size_t pos = 0;
    while (pos < csv.size()) {
        const auto end = std::min(csv.find('\n', pos), csv.size());
        const std::string_view line = csv.substr(pos, end - pos);
        pos = end + 1;
        ++lineno;
        if (line.empty() || line.front() == '#') continue;
        if (!header) {
            if (line != "h,rho,h_over_hcm,rho_over_rho0")
                throw InputError(fmt::format("profile.csv line {}: expected the header "
                                             "h,rho,h_over_hcm,rho_over_rho0",
                                             lineno));
            header = true;
            continue;
        }
        double v[4];
        const char* p = line.data();
        const char* const e = line.data() + line.size();
        for (int k = 0; k < 4; ++k) {
            const auto r = std::from_chars(p, e, v[k]);
            const bool last = k == 3;
            if (r.ec != std::errc{} || (last ? r.ptr != e : (r.ptr == e || *r.ptr != ',')))
                throw InputError(fmt::format("profile.csv line {}: not four numbers h,rho,"
                                             "h_over_hcm,rho_over_rho0",
                                             lineno));
            p = r.ptr + 1;
        }
        t.h.push_back(v[0]);
        t.rho.push_back(v[1]);
        t.h_over_hcm.push_back(v[2]);
        t.rho_over_rho0.push_back(v[3]);
    }
    if (!header) throw InputError("profile.csv: no header line h,rho,h_over_hcm,rho_over_rho0");
    return t;
}

} // namespace vibrobed
