#pragma once
// Claims on runs, so that several processes sharing one sweep directory (two `vibrobed sweep`
// started on the same directory, shards of a Slurm array, GNU parallel) share the points
// instead of all running every point: a worker runs a point only while it holds the claim
// DIR/runs/<run_id>/claim.lock, an exclusive flock(2) that the kernel releases when the
// process ends, however it ends (kill -9 included), so a claim never goes stale. The lock
// files stay (empty); they are not part of a run's results.
#include <string>

namespace vibrobed {

class RunClaim {
  public:
    /// Tries to claim run_id in out_dir without waiting; claimed() tells whether it
    /// succeeded (false: another process holds it). Throws std::runtime_error if the lock
    /// file cannot be created.
    RunClaim(const std::string& out_dir, const std::string& run_id);
    ~RunClaim();
    RunClaim(const RunClaim&) = delete;
    RunClaim& operator=(const RunClaim&) = delete;

    [[nodiscard]] bool claimed() const { return fd_ >= 0; }

  private:
    int fd_ = -1;
};

} // namespace vibrobed
