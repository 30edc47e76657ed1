#pragma once
// A unique temporary directory for one test, removed at scope exit.
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>

namespace skinspace::testing {

class TempDir {
public:
    TempDir() {
        std::random_device rd;
        m_path = std::filesystem::temp_directory_path() /
                 ("skinspace_test_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
        std::filesystem::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string file(const std::string& name) const { return (m_path / name).string(); }
    const std::filesystem::path& path() const { return m_path; }

private:
    std::filesystem::path m_path;
};

inline std::string root() {
    const char* r = std::getenv("SKINSPACE_ROOT");
    return r ? r : SKINSPACE_ROOT_DIR;
}

}  // namespace skinspace::testing
