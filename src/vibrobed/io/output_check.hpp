#pragma once
// Checks of an output directory before a run (docs/reliability.md): it must be writable and
// hold enough free space for what the run will write, so that a full or read-only disk is
// found before the simulation instead of after it.
#include <optional>
#include <string>

namespace vibrobed {

/// Free space for an unprivileged user on the file system of path [bytes] (statvfs
/// f_bavail x f_frsize); nullopt if it cannot be determined.
std::optional<double> free_bytes(const std::string& path);

/// Throws InputError naming option and dir when dir (an existing directory) is not
/// writable (a probe file cannot be created) or has less free space than
/// 1.1 needed_bytes + 1 MiB.
void check_output_directory(const std::string& dir, double needed_bytes,
                            const std::string& option = "--out");

} // namespace vibrobed
