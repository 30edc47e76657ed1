// core/output_policy.h and core/input_limits.h: which outputs are renamed over and which are
// written through, what counts as "the same file", which temporaries are stale, and the bounds
// on reading inputs (tests/cli/file_safety_test.cpp runs the same cases through the CLI).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/input_limits.h"
#include "core/output_policy.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

std::string read(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(OutputPolicy, RegularAndNewPathsAreReplacedSymlinksResolvedNodesWrittenThrough) {
    testing::TempDir dir;
    std::ofstream(dir.file("a.csv")) << "x";
    fs::create_symlink("a.csv", dir.file("link.csv"));
    ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0644), 0);
    EXPECT_EQ(resolve_output(dir.file("a.csv")).kind, OutputKind::replace_atomically);
    EXPECT_EQ(resolve_output(dir.file("new.csv")).kind, OutputKind::replace_atomically);
    const OutputTarget link = resolve_output(dir.file("link.csv"));
    EXPECT_EQ(link.kind, OutputKind::replace_atomically);
    EXPECT_EQ(fs::path(link.path), fs::path(dir.file("a.csv")));
    EXPECT_EQ(resolve_output(dir.file("fifo")).kind, OutputKind::write_through);
    for (const char* p : {"-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"}) {
        const OutputTarget t = resolve_output(p);
        EXPECT_EQ(t.kind, OutputKind::write_through) << p;
        EXPECT_EQ(t.fd, 1) << p;
    }
    EXPECT_EQ(resolve_output("/dev/null").kind, OutputKind::write_through);
    EXPECT_THROW(resolve_output(dir.path().string()), std::runtime_error);
    EXPECT_THROW(resolve_output(""), std::runtime_error);
}

TEST(OutputPolicy, WritingThroughASymlinkReplacesTheTargetAndKeepsTheLink) {
    testing::TempDir dir;
    std::ofstream(dir.file("target")) << "old";
    fs::create_symlink("target", dir.file("link"));
    write_file_atomically(dir.file("link"), "new");
    EXPECT_TRUE(fs::is_symlink(dir.file("link")));
    EXPECT_EQ(read(dir.file("target")), "new");
    write_atomically("/dev/null", [](const std::string& spool) { std::ofstream(spool) << "spooled"; });
    EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST(OutputPolicy, SameFileIsFoundThroughLinksAndSkipsMissingPaths) {
    testing::TempDir dir;
    std::ofstream(dir.file("in")) << "x";
    std::ofstream(dir.file("other")) << "x";
    fs::create_symlink("in", dir.file("sym"));
    fs::create_hard_link(dir.file("in"), dir.file("hard"));
    for (const char* out : {"in", "sym", "hard"})
        EXPECT_THROW(refuse_output_over_inputs({dir.file(out)}, {dir.file("in")}), std::runtime_error) << out;
    EXPECT_NO_THROW(refuse_output_over_inputs({dir.file("other"), dir.file("missing"), "-"},
                                              {dir.file("in"), "", "-", dir.file("missing")}));
    try {
        refuse_output_over_inputs({dir.file("sym")}, {dir.file("in")});
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("is the same file as input"), std::string::npos) << e.what();
    }
}

TEST(OutputPolicy, OnlyTemporariesOfDeadProcessesAreStale) {
    testing::TempDir dir;
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    ::waitpid(dead, nullptr, 0);
    const std::string base = dir.file("out.exr");
    const std::string stale = base + ".tmp." + std::to_string(dead) + ".3";
    const std::string live = base + ".tmp." + std::to_string(::getppid()) + ".0";
    const std::string foreign = base + ".tmp.12.x", other = dir.file("else.exr.tmp." + std::to_string(dead) + ".0");
    for (const auto& p : {stale, live, foreign, other}) std::ofstream(p) << "x";
    EXPECT_EQ(remove_stale_temporaries(base), 1);
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(live) && fs::exists(foreign) && fs::exists(other));
}

TEST(InputLimits, TextIsBoundedNulStopsAndEnvironmentRaisesTheBound) {
    testing::TempDir dir;
    std::ofstream(dir.file("a.csv")) << std::string(5000, 'a');
    ::setenv("SKINSPACE_MAX_CSV_MB", "0.001", 1);  // 1048 bytes
    EXPECT_THROW(read_input_text(dir.file("a.csv"), InputKind::csv), std::runtime_error);
    ::setenv("SKINSPACE_MAX_CSV_MB", "1", 1);
    EXPECT_EQ(read_input_text(dir.file("a.csv"), InputKind::csv).size(), 5000u);
    ::setenv("SKINSPACE_MAX_CSV_MB", "-3", 1);
    EXPECT_THROW(input_limit_bytes(InputKind::csv), std::runtime_error);
    ::unsetenv("SKINSPACE_MAX_CSV_MB");
    EXPECT_EQ(input_limit_bytes(InputKind::csv), 1024ull << 20);
    try {
        read_input_text("/dev/zero", InputKind::csv);
        ADD_FAILURE() << "/dev/zero read as text";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("NUL byte at offset 0"), std::string::npos) << e.what();
    }
    EXPECT_THROW(check_input_file("/dev/zero", InputKind::table), std::runtime_error);
    EXPECT_THROW(read_input_binary(dir.path().string(), InputKind::weights), std::runtime_error);
}

TEST(InputLimits, ImageDimensionsAreCheckedAgainstTheirLimit) {
    EXPECT_NO_THROW(check_image_dimensions("a.png", 8192, 8192));
    EXPECT_THROW(check_image_dimensions("a.png", 65535, 65535), std::runtime_error);
    EXPECT_THROW(check_image_dimensions("a.png", 0, 10), std::runtime_error);
    ::setenv("SKINSPACE_MAX_IMAGE_MPIXELS", "5000", 1);
    EXPECT_NO_THROW(check_image_dimensions("a.png", 65535, 65535));
    ::unsetenv("SKINSPACE_MAX_IMAGE_MPIXELS");
}

}  // namespace
}  // namespace skinspace
