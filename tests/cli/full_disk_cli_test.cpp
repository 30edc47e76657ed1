// `skinspace bake` onto a full disk (support/full_disk.h): exit 1 with a clear message, no
// table and no temporary; the checkpoints made before the disk filled up are kept, so the
// rerun after freeing space resumes.
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>

#include "support/cli.h"
#include "support/full_disk.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

TEST(FullDiskCli, BakeReportsTheFullDiskAndLeavesNoTable) {
    testing::TempDir dir;
    std::string cfg = dir.file("bake.toml");
    std::ofstream(cfg) << "[bake]\nmodel = \"" << testing::root() << "/config/model.toml\"\nseed = 5\nwalks = 1000"
                       << "\npca_components = 3\nwavelengths = \"420,560,700,940\"\n"
                       << "[grid.melanin]\nnodes = 3\nwarp = \"cbrt\"\n[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
                       << "[grid.blood]\nnodes = 3\nwarp = \"quartic_root\"\n[grid.oxygenation]\nnodes = 2\nwarp = \"linear\"\n"
                       << "[grid.thickness_um]\nnodes = 2\nwarp = \"sqrt\"\n";
    std::string out = dir.file("t.h5"), err = dir.file("err.txt");
    // 8 KiB: the checkpoints (~0.7 KB each) fit, the table (tens of KB) does not.
    auto r = testing::in_child_with_file_limit(8192, [&]() -> int {
        int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 2);
        std::string cli = testing::cli_path();
        ::execl(cli.c_str(), "skinspace", "bake", "--quiet", "--config", cfg.c_str(), "-o", out.c_str(), (char*)nullptr);
        return 127;
    });
    std::string msg = testing::slurp(err);
    EXPECT_EQ(r.exit_code, 1) << msg;
    EXPECT_NE(msg.find("skinspace: error: cannot write table '" + out + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("disk full"), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(testing::temporaries_in(dir.path()), 0);
    EXPECT_TRUE(fs::is_directory(out + ".ckpt"));

    auto again = testing::run_cli("bake --config '" + cfg + "' -o '" + out + "'", dir.path());
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_NE(again.err.find("0 wavelengths computed, 4 resumed"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace skinspace
