#pragma once
// A small baked table shared by the forward / inverse tests (seconds to bake): grid 6/3/5/3/4
// in the default warps and ranges, 380-1000 nm at 20 nm, 8 PCA components. Baked once per test
// process into a temp dir (removed at exit) and read back through table_io, as users do.
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "physics/skin_params.h"
#include "support/temp_dir.h"
#include "bake/bake.h"
#include "bake/bake_config.h"
#include "table/table_io.h"

namespace skinspace::testing {

inline std::string maps_bake_text(int walks = 6000, uint64_t seed = 5) {
    return "[bake]\nmodel = \"model.toml\"\nseed = " + std::to_string(seed) +
           "\nwalks = " + std::to_string(walks) +
           "\npca_components = 8\nwavelengths = \"380:1000:20\"\n"
           "[grid.melanin]\nnodes = 6\nwarp = \"cbrt\"\n"
           "[grid.eumelanin_ratio]\nnodes = 3\nwarp = \"linear\"\n"
           "[grid.blood]\nnodes = 5\nwarp = \"quartic_root\"\n"
           "[grid.oxygenation]\nnodes = 3\nwarp = \"linear\"\n"
           "[grid.thickness_um]\nnodes = 4\nwarp = \"sqrt\"\n";
}

struct MapsTable {
    TempDir dir;
    std::string path;
    std::shared_ptr<const SkinTable> table;
};

// The shared table and its file (baked on first use; thread-safe by static initialisation).
inline const MapsTable& maps_fixture() {
    static MapsTable m;
    static const bool baked = [] {
        MapsTable& r = m;
        BakeConfig cfg = parse_bake_config(maps_bake_text(), root() + "/config/maps_test.toml",
                                           root() + "/config");
        BakeOptions o;
        o.output = r.dir.file("maps.h5");
        o.progress = false;
        run_bake(cfg, o);
        r.path = o.output;
        r.table = std::make_shared<const SkinTable>(read_table(o.output, TableReadOptions{false}));
        return true;
    }();
    (void)baked;
    return m;
}
inline std::shared_ptr<const SkinTable> maps_table() { return maps_fixture().table; }
inline const std::string& maps_table_path() { return maps_fixture().path; }

// A tone uniform in the warped coordinates over the MODEL.md typical-skin ranges.
inline SkinParams random_typical(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> U(0, 1);
    SkinParams p;
    const ParamArray& lo = kTypicalSkinMin;
    const ParamArray& hi = kTypicalSkinMax;
    p.melanin = std::pow(std::cbrt(lo[0]) + U(rng) * (std::cbrt(hi[0]) - std::cbrt(lo[0])), 3);
    p.eumelanin_ratio = lo[1] + (hi[1] - lo[1]) * U(rng);
    p.blood = std::pow(std::pow(lo[2], 0.25) + U(rng) * (std::pow(hi[2], 0.25) - std::pow(lo[2], 0.25)), 4);
    p.oxygenation = lo[3] + (hi[3] - lo[3]) * U(rng);
    p.thickness_um = lo[4] + (hi[4] - lo[4]) * U(rng);
    return p;
}

}  // namespace skinspace::testing
