#include "vibrobed/scenario/box.hpp"

#include <fmt/format.h>
#include <string>

namespace vibrobed {
namespace {

std::string num(double v) { return number_text(v); }

const char* top_name(TopBoundary t) {
    return t == TopBoundary::open   ? "\"open\""
           : t == TopBoundary::wall ? "\"wall\""
                                    : "\"periodic\"";
}

/// A length that must be finite, > 0 and at least one bead diameter.
void check_length(std::vector<InputError>& out, const char* key, double v, double dmax) {
    if (!(v > 0.0 && std::isfinite(v)))
        out.emplace_back(key, num(v), "must be > 0 [m]");
    else if (dmax > 0.0 && v < dmax)
        out.emplace_back(key, num(v),
                         fmt::format("must be at least one bead diameter (d_max = {} m from particles.diameter)", dmax));
}

} // namespace

std::vector<InputError> box_problems(const Box& b, int dim, double dmax) {
    std::vector<InputError> out;
    if (dim == 1) {
        // The column: beads on the plate along z only; nothing to choose.
        const char* rule = "not allowed with dimension = 1 (the column has no [box] table)";
        if (b.cylinder()) out.emplace_back("box.shape", "\"cylinder\"", rule);
        if (b.width != 0.0) out.emplace_back("box.width", num(b.width), rule);
        if (b.depth != 0.0) out.emplace_back("box.depth", num(b.depth), rule);
        if (b.radius != 0.0) out.emplace_back("box.radius", num(b.radius), rule);
        if (b.sides != SideBoundary::walls) out.emplace_back("box.sides", "\"periodic\"", rule);
        if (!b.has_plate()) out.emplace_back("box.bottom", "\"periodic\"", rule);
        if (!b.open_top()) out.emplace_back("box.top", top_name(b.top), rule);
        if (b.height != 0.0) out.emplace_back("box.height", num(b.height), rule);
        return out;
    }
    if (b.cylinder()) {
        if (dim != 3)
            out.emplace_back("box.shape", "\"cylinder\"", "a cylinder needs dimension = 3");
        if (b.width != 0.0)
            out.emplace_back("box.width", num(b.width),
                             "not allowed with shape = \"cylinder\" (give radius)");
        if (b.depth != 0.0)
            out.emplace_back("box.depth", num(b.depth),
                             "not allowed with shape = \"cylinder\" (give radius)");
        if (b.sides != SideBoundary::walls)
            out.emplace_back("box.sides", "\"periodic\"",
                             "not allowed with shape = \"cylinder\" (its side is a curved wall)");
        if (!(b.radius > 0.0 && std::isfinite(b.radius)))
            out.emplace_back("box.radius", num(b.radius), "must be > 0 [m]");
        else if (dmax > 0.0 && 2.0 * b.radius < dmax)
            out.emplace_back("box.radius", num(b.radius),
                             fmt::format("the cylinder must be at least one bead diameter wide "
                                         "(2 radius >= {} m)",
                                         dmax));
    } else {
        check_length(out, "box.width", b.width, dmax);
        if (b.radius != 0.0)
            out.emplace_back("box.radius", num(b.radius),
                             dim == 3 ? "only with shape = \"cylinder\""
                                      : "not allowed in 2D (a cylinder needs dimension = 3)");
        if (dim == 3) {
            if (b.depth != 0.0) check_length(out, "box.depth", b.depth, dmax);
        } else if (b.depth != 0.0) {
            out.emplace_back("box.depth", num(b.depth),
                             "not allowed in 2D (the box has width only; depth needs "
                             "dimension = 3)");
        }
    }
    if ((b.bottom == BottomBoundary::periodic) != (b.top == TopBoundary::periodic)) {
        if (b.top == TopBoundary::periodic)
            out.emplace_back("box.top", "\"periodic\"",
                             "a periodic top needs a periodic bottom (bottom = \"periodic\")");
        else
            out.emplace_back("box.bottom", "\"periodic\"",
                             "a periodic bottom needs a periodic top (top = \"periodic\")");
    }
    if (!b.open_top()) {
        if (!(b.height > 0.0 && std::isfinite(b.height)))
            out.emplace_back("box.height", num(b.height),
                             "must be > 0 [m] when the top is not open");
        else if (dmax > 0.0 && b.height < dmax)
            out.emplace_back("box.height", num(b.height),
                             fmt::format("must be at least one bead diameter (d_max = {} m from particles.diameter)", dmax));
    } else if (b.height != 0.0) {
        out.emplace_back("box.height", num(b.height),
                         "not allowed with an open top (top = \"open\")");
    }
    return out;
}

} // namespace vibrobed
