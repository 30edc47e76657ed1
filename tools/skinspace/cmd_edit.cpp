// skinspace edit: parameter edits on a maps EXR (tan, blush, pallor, de-occlusion, or any map).
#include <omp.h>

#include <cstdio>

#include "cli_errors.h"
#include "commands.h"
#include "core/format.h"
#include "maps_batch.h"
#include "core/paths.h"
#include "core/output_policy.h"
#include "image/edit_maps.h"
#include "image/exr_layers.h"
#include "image/udim.h"
#include "inverse/maps_csv.h"

namespace skinspace::cli {

void add_edit_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "edit",
        "Edit the maps of a maps EXR: each map takes x<factor> (multiply), +<d> / -<d> (add) or =<value> (set), "
        "clamped to the table's ranges; presets tan, blush, pallor, deocclude; optional --mask with --feather. "
        "Render the result with `skinspace reconstruct`.");
    struct Opts {
        std::vector<std::string> maps;
        std::string output, table, mask, preset, compression = "zip";
        std::string melanin, eumelanin_ratio, blood, oxygenation, thickness_um, occlusion;
        double feather = 0;
        bool force_table = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("maps", o->maps, "maps EXR(s), or tile patterns (maps.<UDIM>.exr, maps.####.exr)")->required();
    cmd->add_option("-o,--output", o->output,
                    "edited maps EXR (written atomically); with several inputs: the tile token, {stem} or a folder")
        ->required();
    cmd->add_flag("--force-table", o->force_table,
                  "use --table (or the default) even when the maps record another table's id (skinspace:table_id)");
    cmd->add_option("--table", o->table, "table file (default lut/default.h5; its ranges bound the edits)");
    cmd->add_option("--preset", o->preset, "tan | blush | pallor | deocclude (applied before the edits below)");
    cmd->add_option("--melanin", o->melanin, "e.g. x1.3, +0.02, =0.1");
    cmd->add_option("--eumelanin-ratio", o->eumelanin_ratio, "e.g. +0.02");
    cmd->add_option("--blood", o->blood, "e.g. +0.02, x0.5");
    cmd->add_option("--oxygenation", o->oxygenation, "e.g. =0.6");
    cmd->add_option("--thickness-um", o->thickness_um, "e.g. x0.8");
    cmd->add_option("--occlusion", o->occlusion, "e.g. =1 (remove baked shading)");
    cmd->add_option("--mask", o->mask, "weight image of the same size (0..1): where to edit");
    cmd->add_option("--feather", o->feather, "soften the mask's edges over about PX pixels");
    cmd->add_option("--compression", o->compression, "EXR compression, lossless: zip (default), zips, piz, rle, none")
        ->check(CLI::IsMember({"zip", "zips", "piz", "rle", "none"}));
    cmd->callback([o]() {
        EditOptions opt;
        if (!o->preset.empty()) opt.edits = usage_checked([&] { return preset_edits(o->preset); });
        const std::pair<const char*, const std::string*> maps[] = {
            {"melanin", &o->melanin},         {"eumelanin_ratio", &o->eumelanin_ratio},
            {"blood", &o->blood},             {"oxygenation", &o->oxygenation},
            {"thickness_um", &o->thickness_um}, {"occlusion", &o->occlusion}};
        for (const auto& [name, text] : maps)
            if (!text->empty()) opt.edits.push_back(usage_checked([&] { return parse_param_edit(name, *text); }));
        if (opt.edits.empty())
            throw UsageError("no edit given: use --preset or e.g. --melanin x1.3 (see `skinspace edit --help`)");
        if (!(o->feather >= 0 && o->feather <= 1e4))
            throw UsageError("--feather " + format_number(o->feather) + " is outside 0..10000 pixels");
        if (o->feather > 0 && o->mask.empty()) throw UsageError("--feather needs --mask (it softens the mask's edges)");
        opt.mask_path = o->mask;
        opt.feather_px = o->feather;
        opt.exr.compression = o->compression;
        if (!o->preset.empty()) opt.description = "preset " + o->preset;
        set_exr_threads(omp_get_max_threads());
        MapsBatch batch{o->maps, o->output, o->table, "_edited.exr", {o->mask}, o->force_table, "left unedited"};
        run_maps_batch(batch, [&](const ForwardMap& forward, const std::string& in, const std::string& out) {
            return edit_maps(forward, in, out, opt);
        });
    });
}

}  // namespace skinspace::cli
