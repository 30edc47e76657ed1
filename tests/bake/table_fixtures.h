#pragma once
// Tiny bake configs for the table tests (seconds, not minutes).
#include <string>

#include "support/temp_dir.h"
#include "bake/bake_config.h"

namespace skinspace::testing {

inline std::string tiny_bake_text(int walks = 3000, const std::string& wavelengths = "420,560,700,940",
                                  int pca = 3) {
    return "[bake]\nmodel = \"model.toml\"\nseed = 11\nwalks = " + std::to_string(walks) +
           "\npca_components = " + std::to_string(pca) + "\nwavelengths = \"" + wavelengths +
           "\"\n"
           "[grid.melanin]\nnodes = 3\nwarp = \"cbrt\"\n"
           "[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
           "[grid.blood]\nnodes = 3\nwarp = \"quartic_root\"\n"
           "[grid.oxygenation]\nnodes = 2\nwarp = \"linear\"\n"
           "[grid.thickness_um]\nnodes = 3\nwarp = \"sqrt\"\n";
}

inline BakeConfig tiny_bake(int walks = 3000, const std::string& wavelengths = "420,560,700,940", int pca = 3) {
    return parse_bake_config(tiny_bake_text(walks, wavelengths, pca), root() + "/config/tiny_test.toml",
                             root() + "/config");
}

}  // namespace skinspace::testing
