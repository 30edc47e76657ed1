#include "core/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

#include "support/temp_dir.h"

namespace skinspace {
namespace {

TEST(AtomicFile, WritesAndReplaces) {
    testing::TempDir dir;
    std::string p = dir.file("out.txt");
    write_file_atomically(p, "one");
    write_file_atomically(p, "two");
    std::ifstream f(p);
    std::string s;
    f >> s;
    EXPECT_EQ(s, "two");
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(AtomicFile, FailedWriteLeavesOldFileAndNoTemporary) {
    testing::TempDir dir;
    std::string p = dir.file("out.txt");
    write_file_atomically(p, "old");
    EXPECT_THROW(write_atomically(p, [](const std::string& tmp) {
                     std::ofstream(tmp) << "half";
                     throw std::runtime_error("simulated failure");
                 }),
                 std::runtime_error);
    std::ifstream f(p);
    std::string s;
    f >> s;
    EXPECT_EQ(s, "old");
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(AtomicFile, UnwritableDirectoryIsAClearError) {
    try {
        write_file_atomically("/nonexistent_dir_xyz/out.txt", "x");
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_xyz/out.txt"), std::string::npos);
    }
}

}  // namespace
}  // namespace skinspace
