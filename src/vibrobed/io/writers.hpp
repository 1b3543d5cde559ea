#pragma once
// Output files of a run (docs/FORMATS.md). Every file is written to NAME.tmp, flushed to
// disk and renamed, so a file that exists is complete and survives a crash or power loss
// (docs/reliability.md); every file starts with the program version, the seed and the
// resolved scenario.
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/observe/snapshot.hpp"

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vibrobed {

/// Creates the output directory (and its missing parents); throws InputError if it exists
/// and is not empty, so nothing already written is ever overwritten. Returns the
/// directories it created, innermost first (none if dir existed).
std::vector<std::string> prepare_output_directory(const std::string& dir);

/// Removes the directories prepare_output_directory made (its result), innermost first,
/// each only if empty; stops at the first that is not.
void remove_created_directories(const std::vector<std::string>& made);

/// flock(fd, LOCK_EX | LOCK_NB), retried while a signal interrupts it: 0 when the lock is
/// taken, else the errno (EWOULDBLOCK: another open file description holds it).
int lock_exclusive_nonblocking(int fd);

/// An exclusive claim on a run directory while a run or resume writes into it (flock on the
/// directory itself, released when the process ends, however it ends). Throws InputError
/// naming `option` when another process holds it.
class DirectoryLock {
  public:
    DirectoryLock(const std::string& dir, const std::string& option);
    ~DirectoryLock();
    DirectoryLock(const DirectoryLock&) = delete;
    DirectoryLock& operator=(const DirectoryLock&) = delete;

  private:
    int fd_ = -1;
};

/// A new run's output directory: made or checked new or empty (prepare_output_directory),
/// then claimed for this process (DirectoryLock, naming `option`), and under the claim
/// checked again to be empty (another process may have filled it meanwhile). `created`, if
/// given, gets the directories made (for remove_created_directories on failure).
[[nodiscard]] std::unique_ptr<DirectoryLock>
claim_new_directory(const std::string& dir, const std::string& option = "--out",
                    std::vector<std::string>* created = nullptr);

/// Writes content to path atomically and durably: a temporary path.PID-K.tmp of this
/// process's own is written and fsynced, its directory fsynced, then it is renamed to path
/// and the directory fsynced again. After a crash at any moment path is either absent (or
/// its previous version) or complete; two processes writing one path at once each rename a
/// complete file. Throws std::runtime_error on any I/O error, after removing the temporary.
void write_file_atomic(const std::string& path, const std::string& content);

/// Removes the temporaries write_file_atomic left in dir when a process was killed while
/// writing (names NAME.PID-K.tmp; other files, trajectory temporaries among them, are kept).
/// Call it only where no other process can be writing in dir (a claimed run directory).
void remove_stale_temporaries(const std::string& dir);

/// The last steps of write_file_atomic for a file written by other means (a trajectory):
/// fsync tmp and its directory, rename tmp to path, fsync the directory.
void commit_file(const std::string& tmp, const std::string& path);

/// fsync of a file or directory (so a rename or a new entry in it is on disk).
void sync_path(const std::string& path);

/// create_directories that also fsyncs the parent of every directory it creates, so the
/// new directories survive a crash. Returns the directories it created, innermost first.
std::vector<std::string> create_directories_durably(const std::string& dir);

/// "# vibrobed VERSION engine=E seed=S" and "# scenario: {json}" lines for CSV/XYZ files.
std::string comment_header(const nlohmann::json& scenario);

/// profile.csv: h [m], rho [1/m], h/h_cm, rho/rho0 with rho0 = 1/h_cm (paper Figs. 1b, 3, 5).
std::string profile_csv(const Measurement& m, const nlohmann::json& scenario);

/// timeseries.csv: one row per measurement cycle at phase zero.
std::string timeseries_csv(const Measurement& m, const nlohmann::json& scenario);

/// final.csv: the state at the end of a run in the state CSV format particles.initial reads
/// (io/state_csv.hpp; 1D, 2D or 3D, spin columns when spins are tracked; shortest
/// round-trip numbers, so it reads back bit for bit), after the comment lines of
/// comment_header(scenario) and "# final state at t = T s", so that a run can start where
/// another ended.
template <int Dim>
std::string final_state_csv(const Snapshot<Dim>& snapshot, const nlohmann::json& scenario);

} // namespace vibrobed
