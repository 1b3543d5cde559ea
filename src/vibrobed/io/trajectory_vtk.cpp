#include "vibrobed/io/trajectory_vtk.hpp"

#include "vibrobed/core/version.hpp"
#include "vibrobed/io/writers.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace vibrobed {
namespace fs = std::filesystem;
namespace {

/// A bead's vector in VTK's 3D frame: (x, 0, z) in 2D and (0, 0, z) in 1D, as in the XYZ file.
template <int Dim> std::array<double, 3> embed(const Vec<Dim>& v) {
    if constexpr (Dim == 1) return {0.0, 0.0, v[0]};
    else if constexpr (Dim == 2) return {v[0], 0.0, v[1]};
    else return {v[0], v[1], v[2]};
}

/// The angular velocity as a 3D vector: in 2D the rotation in the (x, z) plane, positive
/// counter-clockwise, is the vector -omega e_y (core/vec.hpp).
template <int Dim> std::array<double, 3> embed_spin(const Spin<Dim>& w) {
    if constexpr (Dim == 2) return {0.0, -w[0], 0.0};
    else if constexpr (Dim == 3) return {w[0], w[1], w[2]};
    else return {0.0, 0.0, 0.0};
}

using Buffer = fmt::memory_buffer;

void vectors(Buffer& b, const char* name, std::size_t n, auto&& component3) {
    fmt::format_to(std::back_inserter(b),
                   "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" "
                   "format=\"ascii\">\n",
                   name);
    for (std::size_t i = 0; i < n; ++i) {
        const auto v = component3(i);
        fmt::format_to(std::back_inserter(b), "          {} {} {}\n", v[0], v[1], v[2]);
    }
    fmt::format_to(std::back_inserter(b), "        </DataArray>\n");
}

void scalars(Buffer& b, const char* name, const std::vector<double>& v) {
    fmt::format_to(std::back_inserter(b),
                   "        <DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">\n", name);
    for (const double x : v) fmt::format_to(std::back_inserter(b), "          {}\n", x);
    fmt::format_to(std::back_inserter(b), "        </DataArray>\n");
}

void field(Buffer& b, const char* type, const char* name, const std::string& value) {
    fmt::format_to(std::back_inserter(b),
                   "      <DataArray type=\"{}\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n",
                   type, name, value);
}

/// JSON text that can stand in an XML comment (which must not contain "--"): a '-' after
/// a '-' can only occur inside a JSON string, where \u002d means the same character.
std::string comment_safe_json(const std::string& text) {
    std::string out;
    for (const char c : text) {
        if (c == '-' && !out.empty() && out.back() == '-') out += "\\u002d";
        else out += c;
    }
    return out;
}

} // namespace

template <int Dim>
VtkWriter<Dim>::VtkWriter(std::string pvd_path, TrajectoryInfo info)
    : pvd_path_(std::move(pvd_path)), info_(std::move(info)) {
    const fs::path p(pvd_path_);
    frames_dir_ = (p.parent_path() / p.stem()).string();
    frames_tmp_dir_ = frames_dir_ + ".tmp";
    std::error_code ec;
    fs::remove_all(frames_tmp_dir_, ec);
    fs::create_directories(frames_tmp_dir_, ec);
    if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", frames_tmp_dir_, ec.message()));
}

template <int Dim> void VtkWriter<Dim>::write(const Snapshot<Dim>& s, std::size_t cycle) {
    const std::size_t n = s.size();
    Buffer b;
    auto out = std::back_inserter(b);
    fmt::format_to(out, "<?xml version=\"1.0\"?>\n<!-- vibrobed {} seed={} -->\n", version,
                   info_.scenario.value("seed", 0ULL));
    fmt::format_to(out, "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                        "  <PolyData>\n    <FieldData>\n");
    field(b, "Float64", "TimeValue", fmt::format("{}", s.time));
    field(b, "Int64", "cycle", fmt::format("{}", cycle));
    field(b, "Float64", "plate_position", fmt::format("{}", s.plate_position));
    field(b, "Float64", "plate_velocity", fmt::format("{}", s.plate_velocity));
    fmt::format_to(out, "    </FieldData>\n");
    fmt::format_to(out,
                   "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" "
                   "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                   n, n);
    fmt::format_to(out, "      <PointData Scalars=\"diameter\" Vectors=\"velocity\">\n");
    vectors(b, "velocity", n, [&](std::size_t i) { return embed(s.velocity[i]); });
    if (Dim > 1 && !s.spin.empty())
        vectors(b, "spin", n, [&](std::size_t i) { return embed_spin<Dim>(s.spin[i]); });
    scalars(b, "diameter", s.diameter);
    scalars(b, "mass", s.mass);
    fmt::format_to(out, "      </PointData>\n      <Points>\n");
    vectors(b, "position", n, [&](std::size_t i) { return embed(s.position[i]); });
    fmt::format_to(out, "      </Points>\n      <Verts>\n"
                        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (std::size_t i = 0; i < n; ++i) fmt::format_to(out, "          {}\n", i);
    fmt::format_to(out, "        </DataArray>\n"
                        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (std::size_t i = 1; i <= n; ++i) fmt::format_to(out, "          {}\n", i);
    fmt::format_to(out, "        </DataArray>\n      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");

    const std::string name = fmt::format("cycle_{:06}.vtp", cycle);
    const auto path = fs::path(frames_tmp_dir_) / name;
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(b.data(), static_cast<std::streamsize>(b.size()));
    f.close();
    if (!f) throw std::runtime_error(fmt::format("cannot write {}", path.string()));
    index_.emplace_back(s.time, name);
}

template <int Dim> void VtkWriter<Dim>::commit() {
    for (const auto& [t, name] : index_) sync_path((fs::path(frames_tmp_dir_) / name).string());
    commit_file(frames_tmp_dir_, frames_dir_);
    const std::string rel = fs::path(frames_dir_).filename().string();
    std::string pvd = fmt::format("<?xml version=\"1.0\"?>\n<!-- vibrobed {} scenario: {} -->\n",
                                  version, comment_safe_json(info_.scenario.dump()));
    pvd += "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    for (const auto& [t, name] : index_)
        pvd += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}/{}\"/>\n",
                           t, rel, name);
    pvd += "  </Collection>\n</VTKFile>\n";
    write_file_atomic(pvd_path_, pvd);
}

template class VtkWriter<1>;
template class VtkWriter<2>;
template class VtkWriter<3>;

} // namespace vibrobed
