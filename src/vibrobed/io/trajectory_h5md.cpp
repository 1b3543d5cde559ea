#include "vibrobed/io/trajectory_h5md.hpp"

#include "vibrobed/core/version.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/observe/sampler.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <hdf5.h>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace vibrobed {
namespace {

[[noreturn]] void h5_failure(const std::string& what) {
    throw std::runtime_error(fmt::format("trajectory.h5: HDF5 could not {}", what));
}
void check(herr_t rc, const std::string& what) {
    if (rc < 0) h5_failure(what);
}

/// An HDF5 identifier, closed when it goes out of scope.
class Hid {
  public:
    Hid() = default;
    Hid(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
        if (id_ < 0) h5_failure(what);
    }
    Hid(Hid&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
    Hid& operator=(Hid&& o) noexcept {
        std::swap(id_, o.id_);
        std::swap(close_, o.close_);
        return *this;
    }
    Hid(const Hid&) = delete;
    Hid& operator=(const Hid&) = delete;
    ~Hid() {
        if (id_ >= 0 && close_) close_(id_);
    }
    operator hid_t() const { return id_; } // NOLINT: used as the C API's handle

  private:
    hid_t id_ = -1;
    herr_t (*close_)(hid_t) = nullptr;
};

/// Object-creation properties without modification times, so that the same run gives the
/// same bytes.
Hid group_properties() {
    Hid p(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "create group properties");
    check(H5Pset_obj_track_times(p, false), "disable time tracking");
    return p;
}

Hid make_group(hid_t loc, const char* name) {
    const Hid props = group_properties();
    return Hid(H5Gcreate2(loc, name, H5P_DEFAULT, props, H5P_DEFAULT), H5Gclose,
               fmt::format("create group {}", name));
}

/// A fixed-length string type (H5MD prescribes fixed-length strings).
Hid string_type(std::size_t size, H5T_cset_t cset = H5T_CSET_ASCII) {
    Hid t(H5Tcopy(H5T_C_S1), H5Tclose, "create a string type");
    check(H5Tset_size(t, std::max<std::size_t>(size, 1)), "size a string type");
    check(H5Tset_strpad(t, H5T_STR_NULLPAD), "pad a string type");
    check(H5Tset_cset(t, cset), "set a character set");
    return t;
}

void string_attribute(hid_t loc, const char* name, const std::string& value,
                      H5T_cset_t cset = H5T_CSET_ASCII) {
    const Hid type = string_type(value.size(), cset);
    const Hid space(H5Screate(H5S_SCALAR), H5Sclose, "create a scalar space");
    const Hid a(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                fmt::format("create attribute {}", name));
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    check(H5Awrite(a, type, padded.data()), fmt::format("write attribute {}", name));
}

void string_array_attribute(hid_t loc, const char* name, const std::vector<std::string>& values) {
    std::size_t width = 1;
    for (const auto& v : values) width = std::max(width, v.size());
    std::string buffer(width * values.size(), '\0');
    for (std::size_t k = 0; k < values.size(); ++k) buffer.replace(k * width, values[k].size(), values[k]);
    const Hid type = string_type(width);
    const hsize_t n = values.size();
    const Hid space(H5Screate_simple(1, &n, nullptr), H5Sclose, "create an attribute space");
    const Hid a(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                fmt::format("create attribute {}", name));
    check(H5Awrite(a, type, buffer.data()), fmt::format("write attribute {}", name));
}

void int_attribute(hid_t loc, const char* name, const std::vector<int>& values, bool scalar) {
    const hsize_t n = values.size();
    const Hid space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose,
                    "create an attribute space");
    const Hid a(H5Acreate2(loc, name, H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                fmt::format("create attribute {}", name));
    check(H5Awrite(a, H5T_NATIVE_INT, values.data()), fmt::format("write attribute {}", name));
}

/// A dataset that grows by one row per frame: shape [rows][row...] (a time series of
/// values of shape row; row empty for scalars).
class Series {
  public:
    Series(hid_t loc, const char* name, hid_t file_type, std::vector<hsize_t> row,
           const char* unit)
        : row_(std::move(row)) {
        std::vector<hsize_t> dims{0}, max{H5S_UNLIMITED}, chunk{row_.empty() ? hsize_t{256} : 1};
        for (const hsize_t r : row_) {
            dims.push_back(r);
            max.push_back(r);
            chunk.push_back(std::max<hsize_t>(r, 1));
        }
        const Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data()),
                        H5Sclose, "create a dataspace");
        const Hid props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "create dataset properties");
        check(H5Pset_obj_track_times(props, false), "disable time tracking");
        check(H5Pset_chunk(props, static_cast<int>(chunk.size()), chunk.data()), "set a chunk size");
        ds_ = Hid(H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, props, H5P_DEFAULT),
                  H5Dclose, fmt::format("create dataset {}", name));
        if (unit) string_attribute(ds_, "unit", unit);
    }

    /// Appends one row from data (row's element count values of mem_type).
    void append(const void* data, hid_t mem_type) {
        std::vector<hsize_t> dims{rows_ + 1}, start{rows_}, count{1};
        for (const hsize_t r : row_) {
            dims.push_back(r);
            start.push_back(0);
            count.push_back(r);
        }
        check(H5Dset_extent(ds_, dims.data()), "extend a dataset");
        const Hid file_space(H5Dget_space(ds_), H5Sclose, "get a dataspace");
        check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                                  nullptr),
              "select a frame");
        const Hid mem_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                            H5Sclose, "create a memory space");
        check(H5Dwrite(ds_, mem_type, mem_space, file_space, H5P_DEFAULT, data), "write a frame");
        ++rows_;
    }
    void append(const std::vector<double>& v) { append(v.data(), H5T_NATIVE_DOUBLE); }
    void append(double v) { append(&v, H5T_NATIVE_DOUBLE); }

  private:
    Hid ds_;
    std::vector<hsize_t> row_;
    hsize_t rows_ = 0;
};

/// A time-dependent H5MD element: a group with value and, hard-linked to the clock
/// element's, step and time.
struct Element {
    Hid group;
    Series value;
    Element(hid_t loc, const char* name, std::vector<hsize_t> row, const char* unit, hid_t clock)
        : group(make_group(loc, name)),
          value(group, "value", H5T_IEEE_F64LE, std::move(row), unit) {
        if (clock >= 0) {
            check(H5Lcreate_hard(clock, "step", group, "step", H5P_DEFAULT, H5P_DEFAULT), "link step");
            check(H5Lcreate_hard(clock, "time", group, "time", H5P_DEFAULT, H5P_DEFAULT), "link time");
        }
    }
};

std::string author_name() {
    for (const char* var : {"USER", "LOGNAME"})
        if (const char* v = std::getenv(var); v && *v) return v;
    return "unknown";
}

} // namespace

namespace detail {

/// Handles of an open trajectory.h5, declared so that the file closes last.
struct H5mdFile {
    Hid file;
    Hid particles; // particles/all
    Hid box;
    Hid observables;
    // Created with the first frame, when N and the presence of spins are known.
    std::size_t n = 0;
    bool has_spin = false;
    std::optional<Element> position; // owns step and time
    std::optional<Series> step, time;
    std::optional<Element> velocity, spin, diameter, edges;
    std::optional<Element> h_cm, plate_position, plate_velocity, kinetic_energy, potential_energy;
};

} // namespace detail

template <int Dim>
H5mdWriter<Dim>::H5mdWriter(std::string path, const TrajectoryInfo& info)
    : path_(std::move(path)), info_(info), file_(std::make_unique<detail::H5mdFile>()) {
    auto& f = *file_;
    const Hid create(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "create file properties");
    check(H5Pset_obj_track_times(create, false), "disable time tracking");
    f.file = Hid(H5Fcreate((path_ + ".tmp").c_str(), H5F_ACC_TRUNC, create, H5P_DEFAULT), H5Fclose,
                 fmt::format("create {}.tmp", path_));
    {
        const Hid h5md = make_group(f.file, "h5md");
        int_attribute(h5md, "version", {1, 1}, false);
        const Hid author = make_group(h5md, "author");
        string_attribute(author, "name", author_name());
        const Hid creator = make_group(h5md, "creator");
        string_attribute(creator, "name", "vibrobed");
        string_attribute(creator, "version", std::string(version));
        const Hid modules = make_group(h5md, "modules");
        const Hid units = make_group(modules, "units");
        int_attribute(units, "version", {1, 0}, false);
        string_attribute(units, "system", "SI");
        const Hid parameters = make_group(f.file, "parameters");
        string_attribute(parameters, "scenario", info_.scenario.dump(), H5T_CSET_UTF8);
    }
    const Hid particles = make_group(f.file, "particles");
    f.particles = make_group(particles, "all");
    f.box = make_group(f.particles, "box");
    int_attribute(f.box, "dimension", {Dim}, true);
    std::vector<std::string> boundary;
    for (int k = 0; k < Dim; ++k)
        boundary.emplace_back(info_.periodic[static_cast<std::size_t>(k)] ? "periodic" : "none");
    string_array_attribute(f.box, "boundary", boundary);
    f.observables = make_group(f.file, "observables");
}

template <int Dim> H5mdWriter<Dim>::~H5mdWriter() = default;

template <int Dim> void H5mdWriter<Dim>::write(const Snapshot<Dim>& s, std::size_t cycle) {
    auto& f = *file_;
    const auto n = static_cast<hsize_t>(s.size());
    const hsize_t d = Dim;
    constexpr hsize_t spin_dim = spin_components<Dim>;
    if (frames_ == 0) {
        f.n = s.size();
        f.has_spin = spin_dim > 0 && !s.spin.empty();
        f.position.emplace(f.particles, "position", std::vector<hsize_t>{n, d}, "m", -1);
        f.step.emplace(f.position->group, "step", H5T_STD_I64LE, std::vector<hsize_t>{}, nullptr);
        f.time.emplace(f.position->group, "time", H5T_IEEE_F64LE, std::vector<hsize_t>{}, "s");
        const hid_t clock = f.position->group;
        f.velocity.emplace(f.particles, "velocity", std::vector<hsize_t>{n, d}, "m s-1", clock);
        if (f.has_spin) {
            // 2D: one component per bead (core/vec.hpp), so value is [frames][N].
            auto row = spin_dim == 1 ? std::vector<hsize_t>{n} : std::vector<hsize_t>{n, spin_dim};
            f.spin.emplace(f.particles, "spin", std::move(row), "s-1", clock);
        }
        f.diameter.emplace(f.particles, "diameter", std::vector<hsize_t>{n}, "m", clock);
        f.edges.emplace(f.box, "edges", std::vector<hsize_t>{d}, "m", clock);
        f.h_cm.emplace(f.observables, "h_cm", std::vector<hsize_t>{}, "m", clock);
        f.plate_position.emplace(f.observables, "plate_position", std::vector<hsize_t>{}, "m", clock);
        f.plate_velocity.emplace(f.observables, "plate_velocity", std::vector<hsize_t>{}, "m s-1", clock);
        f.kinetic_energy.emplace(f.observables, "kinetic_energy", std::vector<hsize_t>{}, "J", clock);
        f.potential_energy.emplace(f.observables, "potential_energy", std::vector<hsize_t>{}, "J", clock);
        // Masses do not change: a time-independent element.
        const Hid space(H5Screate_simple(1, &n, nullptr), H5Sclose, "create a dataspace");
        const Hid props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "create dataset properties");
        check(H5Pset_obj_track_times(props, false), "disable time tracking");
        const Hid mass(H5Dcreate2(f.particles, "mass", H5T_IEEE_F64LE, space, H5P_DEFAULT, props,
                                  H5P_DEFAULT),
                       H5Dclose, "create dataset mass");
        string_attribute(mass, "unit", "kg");
        check(H5Dwrite(mass, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.mass.data()),
              "write the masses");
    } else if (s.size() != f.n || (f.has_spin && s.spin.size() != f.n)) {
        throw std::logic_error("trajectory.h5: a frame's bead count or spins differ from the first's");
    }

    const auto step = static_cast<long long>(cycle);
    f.step->append(&step, H5T_NATIVE_LLONG);
    f.time->append(s.time);
    std::vector<double> buf;
    buf.reserve(f.n * Dim);
    auto flat = [&](const std::vector<Vec<Dim>>& v) -> const std::vector<double>& {
        buf.clear();
        for (const auto& x : v) buf.insert(buf.end(), x.c.begin(), x.c.end());
        return buf;
    };
    f.position->value.append(flat(s.position));
    f.velocity->value.append(flat(s.velocity));
    if (f.has_spin) {
        buf.clear();
        for (const auto& w : s.spin) buf.insert(buf.end(), w.begin(), w.end());
        f.spin->value.append(buf);
    }
    f.diameter->value.append(s.diameter);
    std::vector<double> edges(info_.edges.begin(), info_.edges.begin() + Dim);
    edges[Dim - 1] = frame_height(s, info_);
    f.edges->value.append(edges);
    f.h_cm->value.append(com_height(s));
    f.plate_position->value.append(s.plate_position);
    f.plate_velocity->value.append(s.plate_velocity);
    f.kinetic_energy->value.append(kinetic_energy(s));
    f.potential_energy->value.append(potential_energy(s, info_.gravity));
    ++frames_;
}

template <int Dim> void H5mdWriter<Dim>::commit() {
    if (!file_) throw std::logic_error("trajectory.h5: committed twice");
    check(H5Fflush(file_->file, H5F_SCOPE_GLOBAL), "flush the file");
    file_.reset(); // closes every object, the file last
    commit_file(path_ + ".tmp", path_);
}

template class H5mdWriter<1>;
template class H5mdWriter<2>;
template class H5mdWriter<3>;

} // namespace vibrobed
