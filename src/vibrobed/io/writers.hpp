#pragma once
// Output files of a run (docs/FORMATS.md). Every file is written to NAME.tmp and renamed,
// so a file that exists is complete; every file starts with the program version, the seed
// and the resolved scenario.
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/observe/snapshot.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace vibrobed {

/// Creates the output directory; throws InputError if it exists and is not empty, so
/// nothing already written is ever overwritten. Returns true if it created the directory.
bool prepare_output_directory(const std::string& dir);

/// Writes content to path atomically (path.tmp, then rename). On failure the temporary is
/// removed and std::runtime_error names the path and the reason.
void write_file_atomic(const std::string& path, const std::string& content);

/// "# vibrobed VERSION engine=E seed=S" and "# scenario: {json}" lines for CSV/XYZ files.
std::string comment_header(const nlohmann::json& scenario);

/// profile.csv: h [m], rho [1/m], h/h_cm, rho/rho0 with rho0 = 1/h_cm (paper Figs. 1b, 3, 5).
std::string profile_csv(const Measurement& m, const nlohmann::json& scenario);

/// timeseries.csv: one row per measurement cycle at phase zero.
std::string timeseries_csv(const Measurement& m, const nlohmann::json& scenario);

/// Extended-XYZ frames (OVITO): columns species, pos (x, y, z; in 2D y = 0 and z is the
/// height), velo, radius; the comment line carries Time and the plate position.
class XyzWriter {
  public:
    XyzWriter(std::string path, nlohmann::json scenario, double box_width);
    /// Removes the temporary file unless commit() succeeded.
    ~XyzWriter();
    XyzWriter(const XyzWriter&) = delete;
    XyzWriter& operator=(const XyzWriter&) = delete;
    template <int Dim> void write(const Snapshot<Dim>& s, std::size_t cycle);
    /// Closes and renames the file into place; throws std::runtime_error (removing the
    /// temporary) if any frame could not be written.
    void commit();
    [[nodiscard]] std::size_t frames() const { return frames_; }

  private:
    std::string path_;
    std::ofstream out_;
    nlohmann::json scenario_;
    double width_;
    std::size_t frames_ = 0;
    bool committed_ = false;
};

extern template void XyzWriter::write<2>(const Snapshot<2>&, std::size_t);
extern template void XyzWriter::write<3>(const Snapshot<3>&, std::size_t);

} // namespace vibrobed
