#include "vibrobed/paper/figure_plot.hpp"

#include "vibrobed/io/writers.hpp"
#include "vibrobed/paper/plot_script.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

namespace vibrobed {

namespace {
std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}
/// Debian's interpreter first: its python3-matplotlib lives there.
std::string python() {
    for (const char* p : {"/usr/bin/python3", "/usr/local/bin/python3"})
        if (std::filesystem::exists(p)) return p;
    return "python3";
}
} // namespace

void draw_figure(const nlohmann::json& spec, const std::string& base) {
    write_file_atomic(base + ".json", spec.dump(1) + "\n");
    // BASE.py beside BASE.png (redraws it: python3 BASE.py BASE.json BASE); a name of the
    // figure's own, so that no other file next to it is overwritten.
    const std::string script = base + ".py";
    write_file_atomic(script, plot_script);
    const std::string cmd = fmt::format("{} {} {} {} 2>&1", python(), quote(script),
                                        quote(base + ".json"), quote(base));
    std::string out;
    if (FILE* p = popen(cmd.c_str(), "r")) {
        char buf[512];
        while (std::fgets(buf, sizeof buf, p)) out += buf;
        const int rc = pclose(p);
        if (rc == 0) return;
    }
    std::string first = out.substr(0, out.find('\n'));
    if (out.find("No module named 'matplotlib'") != std::string::npos)
        first = "python3-matplotlib is missing (apt-get install python3-matplotlib)";
    else if (const auto last = out.find_last_of('\n', out.size() > 1 ? out.size() - 2 : 0);
             out.find("Traceback") != std::string::npos && last != std::string::npos)
        first = out.substr(last + 1, out.find('\n', last + 1) - last - 1); // the exception
    throw std::runtime_error(fmt::format("drawing {} failed: {}; the figure's data is in {}.json",
                                         base, first, base));
}

nlohmann::json figure_series(const std::string& label, const std::vector<double>& x,
                             const std::vector<double>& y, const std::vector<double>& yerr,
                             const std::string& marker, bool filled) {
    nlohmann::json s = {{"label", label}, {"x", x}, {"y", y}, {"marker", marker},
                        {"filled", filled}};
    if (!yerr.empty()) s["yerr"] = yerr;
    return s;
}

nlohmann::json power_line(const std::string& label, double c, double a, double x0, double x1,
                          const std::string& style) {
    std::vector<double> xs, ys;
    for (int k = 0; k <= 20; ++k) {
        const double x = x0 * std::pow(x1 / x0, k / 20.0);
        xs.push_back(x);
        ys.push_back(c * std::pow(x, a));
    }
    return {{"label", label}, {"x", xs}, {"y", ys}, {"style", style}};
}

} // namespace vibrobed
