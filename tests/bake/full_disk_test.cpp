// The table writer on a full disk (support/full_disk.h): a clear error naming the file and
// the likely cause, and no file left behind, neither the table nor its temporary.
#include <filesystem>
#include <gtest/gtest.h>

#include "support/full_disk.h"
#include "bake/bake.h"
#include "table/table_io.h"
#include "table_fixtures.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

class FullDisk : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir = new testing::TempDir();
        BakeConfig c = testing::tiny_bake(1000, "420,560,700,940", 3);
        BakeOptions o;
        o.output = dir->file("t.h5");
        o.progress = false;
        run_bake(c, o);
        table = new SkinTable(read_table(o.output));
    }
    static void TearDownTestSuite() {
        delete table;
        delete dir;
    }
    static testing::TempDir* dir;
    static SkinTable* table;
};
testing::TempDir* FullDisk::dir = nullptr;
SkinTable* FullDisk::table = nullptr;

void expect_clear_full_disk_error(const testing::ChildOutcome& r, const std::string& path) {
    ASSERT_TRUE(r.threw) << "write_table succeeded on a full disk (exit " << r.exit_code << ")";
    EXPECT_NE(r.message.find("cannot write table '" + path + "'"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("disk full"), std::string::npos) << r.message;
    EXPECT_FALSE(fs::exists(path)) << "a failed write must leave no table";
    EXPECT_EQ(testing::temporaries_in(fs::path(path).parent_path()), 0) << "temporary left behind";
}

TEST_F(FullDisk, TableWriterPastTheFileSizeLimitFailsCleanly) {
    ASSERT_GT(fs::file_size(dir->file("t.h5")), 8192u) << "the table must be larger than the limit";
    // Limits below, at and past the HDF5 superblock and metadata, so that the failure comes
    // at different points of the write.
    for (rlim_t limit : {rlim_t(0), rlim_t(600), rlim_t(4096), rlim_t(8192)}) {
        std::string path = dir->file("limited_" + std::to_string(limit) + ".h5");
        auto r = testing::in_child_with_file_limit(limit, [&] {
            write_table(*table, path);
            return 0;
        });
        SCOPED_TRACE("limit = " + std::to_string(limit) + " bytes");
        expect_clear_full_disk_error(r, path);
    }
}

TEST_F(FullDisk, TableWriterOnAFullFileSystemFailsCleanly) {
    fs::path mnt = dir->path() / "tiny_fs";
    testing::TinyTmpfs fs_mount(mnt, 8192);
    if (!fs_mount.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root / CAP_SYS_ADMIN)";
    std::string path = (mnt / "t.h5").string();
    try {
        write_table(*table, path);
        FAIL() << "write_table succeeded on a full file system";
    } catch (const std::runtime_error& e) {
        testing::ChildOutcome r{true, e.what(), 0};
        expect_clear_full_disk_error(r, path);
    }
    // The space is free again afterwards (nothing hidden left open or behind).
    EXPECT_TRUE(fs::is_empty(mnt));
}

}  // namespace
}  // namespace skinspace
