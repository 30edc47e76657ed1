#pragma once
// The table of the report tests: the grid of tests/forward/maps_fixture.h (6/3/5/3/4 nodes,
// 380-1000 nm at 20 nm, 8 PCA components) with 1500 walks, baked once per build directory and
// shared by every report test process (ctest runs each test in its own process; baking in each
// would cost ~7-20 s apiece). Kept in <build>/tests/report_fixture/, named by the bake text's
// checksum and the table format version; the first process takes a lock (flock) and bakes, the
// others wait and read it. A file that fails to load is baked again. The report tests check the
// reports against the table they are given, so a fixture baked by older physics code is still
// a valid input (delete the folder to refresh it).
#include <filesystem>
#include <memory>
#include <string>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "core/checksum.h"
#include "core/paths.h"
#include "forward/maps_fixture.h"
#include "bake/bake.h"
#include "bake/bake_config.h"
#include "table/table_io.h"

namespace skinspace::testing {

struct ReportFixture {
    std::string path;
    std::shared_ptr<const SkinTable> table;
};

inline const ReportFixture& report_fixture() {
    static const ReportFixture f = [] {
        namespace fs = std::filesystem;
        const std::string text = maps_bake_text(1500, 5);
        const fs::path dir = fs::path(SKINSPACE_CLI_PATH).parent_path() / "tests" / "report_fixture";
        fs::create_directories(dir);
        const std::string tag =
            std::to_string(fnv1a64(text.data(), text.size())) + "_v" + std::to_string(kTableFormatVersion);
        ReportFixture r;
        r.path = (dir / ("maps_" + tag + ".h5")).string();
        const int lock = ::open((r.path + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
        if (lock >= 0) ::flock(lock, LOCK_EX);  // released when the process exits or below
        struct Unlock {
            int fd;
            ~Unlock() {
                if (fd >= 0) ::close(fd);
            }
        } unlock{lock};
        if (fs::exists(r.path)) {
            try {
                r.table = std::make_shared<const SkinTable>(read_table(r.path, TableReadOptions{false}));
                return r;
            } catch (const std::exception&) {
                // stale or damaged: bake again below
            }
        }
        const BakeConfig cfg = parse_bake_config(text, root() + "/config/report_test.toml", root() + "/config");
        BakeOptions o;
        o.output = (dir / ("maps_" + tag + ".h5." + std::to_string(::getpid()))).string();
        o.progress = false;
        run_bake(cfg, o);
        fs::rename(o.output, r.path);
        r.table = std::make_shared<const SkinTable>(read_table(r.path, TableReadOptions{false}));
        return r;
    }();
    return f;
}

}  // namespace skinspace::testing
