#pragma once
// Shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp): a per-process scratch file for
// readers that take a path (HDF5 needs a file; the CSV readers open a path), removed at exit.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace skinspace::fuzz {

// "<dir>/skinspace_fuzz_<pid>_<name>" in /dev/shm when it exists (the targets rewrite it for
// every input; RAM is much faster than disk), else in the temporary directory.
inline std::string scratch_path(const std::string& name) {
    std::filesystem::path dir = std::filesystem::is_directory("/dev/shm")
                                    ? std::filesystem::path("/dev/shm")
                                    : std::filesystem::temp_directory_path();
    static std::string made;  // the last one, removed at exit (one per target)
    made = (dir / ("skinspace_fuzz_" + std::to_string(::getpid()) + "_" + name)).string();
    std::atexit([] { std::remove(made.c_str()); });
    return made;
}

inline void write_file(const std::string& path, const uint8_t* data, size_t size) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("fuzz: cannot write scratch file " + path);
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
}

}  // namespace skinspace::fuzz
