#pragma once
// Atomic output: write to "<path>.tmp.<pid>" in the same directory, fsync, rename over `path`.
// A crash or an exception leaves either the old file or none, never a half-written one.
// Throws std::runtime_error naming the path and the OS reason (permission, full disk, ...).
#include <functional>
#include <string>

namespace skinspace {

// Calls write(tmp_path) to produce the file, then renames. If write throws, the temporary is
// removed and the exception propagates.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

// Convenience for text/binary content already in memory.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace skinspace
