#pragma once
// Reading input files with a size limit, so that a wrong path (a directory, /dev/zero, a
// multi-gigabyte file) is refused with an InputError instead of filling the memory.
#include <cstddef>
#include <string>

namespace vibrobed {

/// Size limit of scenario and sweep files [bytes]: 16 MiB (a scenario is a few hundred bytes;
/// the largest generated sweep files are a few kilobytes).
inline constexpr std::size_t max_text_file_bytes = std::size_t{16} << 20;

/// Reads a whole file. what names it in messages ("scenario file", "sweep file"). Throws
/// InputError when the path does not exist, is a directory, cannot be read, or holds more
/// than limit bytes (it reads at most limit + 1 bytes, so a device such as /dev/zero is
/// refused after limit bytes).
std::string read_text_file(const std::string& path, const std::string& what,
                           std::size_t limit = max_text_file_bytes);

/// "16 MiB", "1.5 GiB", "312 B": a byte count for messages.
std::string byte_text(double bytes);

} // namespace vibrobed
