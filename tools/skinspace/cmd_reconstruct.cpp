// skinspace reconstruct: maps EXR -> albedo EXR (+ spectral / NIR bands, other illuminants).
#include <sstream>

#include <omp.h>

#include <cstdio>

#include "cli_errors.h"
#include "commands.h"
#include "maps_batch.h"
#include "core/paths.h"
#include "core/output_policy.h"
#include "image/exr_layers.h"
#include "image/udim.h"
#include "image/reconstruct.h"
#include "image/working_space.h"
#include "color/illuminant.h"
#include "inverse/maps_csv.h"

namespace skinspace::cli {

void add_reconstruct_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "reconstruct",
        "Maps EXR (from `skinspace invert` or `edit`) -> albedo EXR through the forward map: R, G, B, plus "
        "band_<nm>nm.Y reflectance layers (--bands) and render_<illuminant>.R/G/B renders under other lights (--illuminant).");
    struct Opts {
        std::vector<std::string> maps;
        std::string output, table, colorspace, ocio_config, bands, illuminants, occlusion = "keep",
                                                                                      compression = "zip";
        bool quiet = false, force_table = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("maps", o->maps, "maps EXR(s), or tile patterns (maps.<UDIM>.exr, maps.####.exr)")->required();
    cmd->add_option("-o,--output", o->output,
                    "albedo EXR (written atomically); with several inputs: the tile token, {stem} or a folder")
        ->required();
    cmd->add_flag("--force-table", o->force_table,
                  "use --table (or the default) even when the maps record another table's id (skinspace:table_id)");
    cmd->add_option("--table", o->table, "table file (default lut/default.h5)");
    cmd->add_option("--output-colorspace,--colorspace", o->colorspace,
                    "OCIO space of R, G, B and the renders, e.g. ACEScg (default \"Linear Rec.709 (sRGB)\"); the EXR's "
                    "chromaticities and colorSpace attributes say which");
    cmd->add_option("--ocio-config", o->ocio_config, "OCIO config: a .ocio path or skinspace | aces-cg (default: $OCIO, else the shipped one)");
    cmd->add_option("--bands", o->bands, "reflectance bands in nm: 850,940 or 700:1000:50 (within the table's wavelengths)");
    cmd->add_option("--illuminant", o->illuminants,
                    "comma-separated CIE illuminants for extra renders, e.g. A,FL11,LED-B3 (see `skinspace color --help`)");
    cmd->add_option("--occlusion", o->occlusion, "keep (default: reproduces the input) or remove (de-lit albedo)");
    cmd->add_option("--compression", o->compression, "EXR compression, lossless: zip (default), zips, piz, rle, none")
        ->check(CLI::IsMember({"zip", "zips", "piz", "rle", "none"}));
    cmd->add_flag("-q,--quiet", o->quiet, "no progress on stderr");
    cmd->callback([o]() {
        ReconstructOptions opt;
        if (o->occlusion != "keep" && o->occlusion != "remove")
            throw UsageError("--occlusion '" + o->occlusion + "' is not one of: keep, remove");
        opt.keep_occlusion = o->occlusion == "keep";
        opt.color_space = o->colorspace;
        opt.ocio_config = o->ocio_config;
        if (!o->bands.empty()) opt.bands_nm = usage_checked([&] { return parse_band_list(o->bands); });
        std::stringstream ss(o->illuminants);
        for (std::string item; std::getline(ss, item, ',');)
            if (!item.empty()) opt.illuminants.push_back(item);
        check_illuminant_names(opt.illuminants, "--illuminant");
        // A space the config lacks: a usage error before any file is read (the config's own
        // failures stay runtime errors).
        if (!o->colorspace.empty()) {
            const auto config = open_working_config(o->ocio_config);
            usage_checked([&] { return config->canonical_name(o->colorspace); });
        }
        opt.progress = !o->quiet;
        opt.exr.compression = o->compression;
        set_exr_threads(omp_get_max_threads());
        MapsBatch batch{o->maps, o->output, o->table, "_albedo.exr", {}, o->force_table, "rendered 0 and flagged in fit.invalid"};
        run_maps_batch(batch, [&](const ForwardMap& forward, const std::string& in, const std::string& out) {
            return reconstruct_albedo(forward, in, out, opt);
        });
    });
}

}  // namespace skinspace::cli
