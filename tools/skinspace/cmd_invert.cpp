// skinspace invert: RGB albedo (an image, or a CSV of colours) -> skin parameters + occlusion.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <stdexcept>

#include <omp.h>

#include "color/ocio_convert.h"
#include "cli_errors.h"
#include "commands.h"
#include "core/output_policy.h"
#include "core/atomic_file.h"
#include "core/resources.h"
#include "image/exr_layers.h"
#include "image/previews.h"
#include "image/rgb_reader.h"
#include "core/paths.h"
#include "image/texture_invert.h"
#include "inverse/cache_store.h"
#include "inverse/exposure.h"
#include "inverse/maps_csv.h"
#include "mlp/skin_mlp.h"
#include "batch.h"
#include "tile_pool.h"
#include "core/clock.h"
#include "image/maps_layout.h"
#include "image/udim.h"
#include "image/working_space.h"

namespace skinspace::cli {

namespace {

void print_invert_summary(const TextureInvertSummary& s, const std::string& method, const std::string& tile) {
    std::fprintf(stderr,
                 "skinspace: %s%sinverted %llu of %llu pixels (%d x %d, %s -> working linear Rec.709, method %s): "
                 "%llu in gamut (cache: %llu taken, %llu missed; %llu distinct colours inverted, %llu of them fitted), residual dE00 median %.3f p99 %.3f; bad input pixels: %llu non-finite, %llu "
                 "zero or negative (flagged in_gamut 0); seconds: read %.2f convert %.2f invert %.2f write %.2f\n",
                 tile.c_str(), tile.empty() ? "" : ": ", (unsigned long long)s.inverted, (unsigned long long)s.pixels,
                 s.width, s.height, s.source_color_space.c_str(), method.c_str(), (unsigned long long)s.in_gamut,
                 (unsigned long long)s.cache.taken, (unsigned long long)s.cache.misses,
                 (unsigned long long)s.cache.inverted_distinct, (unsigned long long)s.cache.refined_distinct,
                 s.residual_median_de00, s.residual_p99_de00,
                 (unsigned long long)s.non_finite, (unsigned long long)s.non_positive, s.seconds_read, s.seconds_convert,
                 s.seconds_invert, s.seconds_write);
}

// --exposure auto: the gain from the histogram of every input's skin, printed (or the warning
// that it is undefined). Returns the gain to apply (1 when undefined).
double report_auto_exposure(const ExposureHistogram& h, bool quiet) {
    const auto k = h.auto_gain();
    if (!k) {
        std::fprintf(stderr,
                     "skinspace: warning: --exposure auto: the gain is undefined: none of the %llu skin pixels has a "
                     "colour the model can make at any gain (all black, all white or not skin?); using gain 1\n",
                     (unsigned long long)h.unreachable());
        return 1.0;
    }
    if (!quiet)
        std::fprintf(stderr,
                     "skinspace: exposure: gain %.4f (auto: the largest gain <= 1 with %.1f %% of the skin inside the "
                     "gamut; at gain 1, %.1f %% of it was outside; %llu of %llu skin pixels have a colour no gain "
                     "brings inside)\n",
                     *k, 100.0 * kAutoInGamutShare, 100.0 * (1.0 - h.share_inside(1.0)),
                     (unsigned long long)h.unreachable(), (unsigned long long)(h.reachable() + h.unreachable()));
    return *k;
}

}  // namespace

void add_invert_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "invert",
        "RGB albedo -> skin parameters and occlusion o (rgb = o * albedo(parameters)).\n"
        "Image mode: `skinspace invert IMAGE -o maps.exr`: EXR (half/float, any layer), PNG, JPEG, TIFF; "
        "writes one multi-layer EXR (the albedo as the default R, G, B and albedo.R/G/B, in linear Rec.709 or --output-colorspace; params.*, fit.residual_de00, fit.in_gamut, "
        "fit.mask (with --mask), uncertainty.*), lossless, streamed in strips.\n"
        "CSV mode: `skinspace invert --rgb-csv C.csv -o P.csv`: columns r,g,b -> r,g,b, melanin, eumelanin_ratio, "
        "blood, oxygenation, thickness_um, occlusion, residual_de00 (CIEDE2000 of the fit), in_gamut (1 = explained "
        "within 1 dE00), uncertainty_<name> (spread among colours within ~1 dE00, natural units).");
    struct Opts {
        std::vector<std::string> images;
        std::string table, rgb_csv, output, method, colorspace, ocio_config, mask, layer, previews, mlp, output_colorspace;
        std::string refine = "untrusted", compression = "piz", layout = "multi", exposure;
        int strip_rows = 64, zip_level = 4;
        std::string parallel_tiles = "auto", prior = "table";
        double unoccluded = PosteriorOptions{}.unoccluded_fraction;
        bool quiet = false, full_float = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("image", o->images,
                    "input image(s) (EXR, PNG, JPEG, TIFF), or tile patterns: face.<UDIM>.exr, face.<UVTILE>.exr, "
                    "face.%04d.exr, face.####.exr; several in one call load the table and cache once. Or use --rgb-csv");
    cmd->add_option("--table", o->table, "table file (default lut/default.h5)");
    cmd->add_option("--rgb-csv", o->rgb_csv, "colour CSV with columns r,g,b (instead of an image)");
    cmd->add_option("--colorspace", o->colorspace,
                    "OCIO colour space of the input (a name, alias or role of the shipped config, or of --ocio-config / $OCIO). "
                    "Default: the file's own tags (EXR colorSpace / oiio:ColorSpace, else its chromaticities, converted with "
                    "Bradford adaptation; PNG/JPEG/TIFF: OIIO's colour space from ICC / EXIF), else the config's roles: EXR and "
                    "float TIFF scene_linear, 8/16-bit files texture_paint (shipped config: \"Linear Rec.709 (sRGB)\", "
                    "\"sRGB - Texture\"); CSV: \"Linear Rec.709 (sRGB)\". A tag that disagrees with --colorspace is a warning");
    cmd->add_option("--ocio-config", o->ocio_config,
                    "OCIO config: a .ocio path, or a shipped one by name: skinspace, aces-cg (the ACES CG config; "
                    "ocio:// built-ins need OCIO >= 2.2). Default: $OCIO, else the shipped skinspace config");
    cmd->add_option("--output-colorspace", o->output_colorspace,
                    "image mode: OCIO space of the maps' albedo (R, G, B and albedo.*), e.g. ACEScg; the EXR's "
                    "colorSpace and chromaticities match (default: the working \"Linear Rec.709 (sRGB)\")");
    CLI::Option* method_opt = cmd->add_option("--method", o->method,
                    "cache (default): trilinear lookup in the RGB cache <table>.cache (for images built and saved "
                    "when absent; for CSV used when present, else flann), the fit where the cache cell is untrusted; flann: kNN over the "
                    "table colours + the fit for every distinct colour; mlp: the compact network's encoder (weights "
                    "--mlp), no fit, no uncertainties");
    cmd->add_option("--mlp", o->mlp, "with --method mlp: weights file (default <table stem>_mlp.bin, e.g. lut/default_mlp.bin)");
    cmd->add_option("--refine", o->refine,
                    "with --method cache: when to run the fit from the interpolated start: never (lookup only), "
                    "untrusted (default), always; residual_de00 is the true one in every mode. With --method mlp: always = the "
                    "table inverse's fit from the encoder's output (default: the encoder alone)");
    cmd->add_option("--mask", o->mask, "image mode: weight image of the same size; pixels with weight <= 0.5 are not inverted");
    cmd->add_option("--layer", o->layer, "image mode: EXR layer holding R, G, B (default: the plain R, G, B)");
    cmd->add_option("--previews", o->previews, "image mode: also write a PNG preview of each map with a colour bar into DIR");
    cmd->add_option("--compression", o->compression, "image mode: EXR compression, lossless: piz (default), zip, zips, rle, none")
        ->check(CLI::IsMember({"piz", "zip", "zips", "rle", "none"}));
    cmd->add_option("--zip-level", o->zip_level, "image mode: zip / zips effort, 1 (fastest) .. 9 (smallest); default 4")
        ->check(CLI::Range(1, 9));
    cmd->add_flag("--float", o->full_float,
                  "image mode: store params.* as FLOAT (default HALF: relative step 4.9e-4, far below the "
                  "inversion's uncertainty, and faster to write)");
    cmd->add_option("--strip-rows", o->strip_rows, "image mode: rows per streamed strip (memory ~0.5 KB x width x rows, checked against the machine's)")
        ->check(CLI::Range(1, 1 << 20));
    cmd->add_option("--parallel-tiles", o->parallel_tiles,
                    "image mode, several inputs: tiles in flight at once, each with its share of the threads: a "
                    "number >= 1, or auto (default: " + std::string(kAutoTilesHelp) + "); never more than the "
                    "available memory holds (~768 bytes a pixel of strip a tile, plus its mask). Output identical "
                    "either way");
    auto* unoccluded_opt = cmd->add_option("--unoccluded-prior", o->unoccluded,
                    "the prior that splits darkening between melanin and occlusion: the probability that a colour "
                    "carries no occlusion (o = 1); otherwise o ~ U[o_min, 1]. Towards 1, dark colours read as melanin; "
                    "towards 0, as occlusion. In [0, 1); default: the prior's (0.5 in the typical box; the "
                    "table's skin prior gives its own) (methods flann and cache)")
        ->check(CLI::Range(0.0, 0.999));
    cmd->add_option("--prior", o->prior,
                    "what chooses among the parameters that all match a colour: table (default: the skin prior of the "
                    "table's model, where measured skin lies in it, see `info`; MODEL.md's typical box when it has "
                    "none) or typical (the typical box always). Never at the cost of the colour (methods flann and cache)");
    cmd->add_option("--layout", o->layout,
                    "image mode: multi (default: one multi-layer EXR) or per-map (-o names a folder: albedo.exr, "
                    "melanin.exr, ..., occlusion.exr, residual_de00.exr, uncertainty_<map>.exr, one channel Y each)")
        ->check(CLI::IsMember({"multi", "per-map"}));
    cmd->add_option("--exposure", o->exposure,
                    "gain applied to the input's linear colours before the inverse: a number > 0, or auto (the largest "
                    "gain <= 1 that puts 99.5 % of the skin, the mask or every pixel, inside the model's gamut; one gain "
                    "over all inputs of the call). Default 1: the input is taken as reflectance, and a warning suggests "
                    "a gain when more than 5 % of the skin is brighter than the model can make. Recorded as "
                    "skinspace:exposure; the maps' albedo holds input x gain");
    cmd->add_flag("-q,--quiet", o->quiet, "no progress or summary on stderr");
    cmd->add_option("-o,--output", o->output,
                    "output (maps EXR for an image, CSV for --rgb-csv; written atomically). With several inputs or a "
                    "pattern: the same tile token (maps.<UDIM>.exr), {stem} (out/{stem}_maps.exr) or a folder (out/)")
        ->required();
    cmd->callback([o, method_opt, unoccluded_opt]() {
        if (o->images.empty() == o->rgb_csv.empty())
            throw UsageError(o->images.empty() ? "give an input image or --rgb-csv C.csv"
                                               : "give either an input image or --rgb-csv, not both");
        const bool image = !o->images.empty();
        const int parallel_tiles = parse_parallel_tiles(o->parallel_tiles);  // before any work
        InverterSetup setup;
        // Everything the command line alone can get wrong is a usage error (exit 2), checked
        // before any file is opened.
        if (method_opt->count() > 0 && o->method.empty())  // "" means the default only when not given
            throw UsageError("--method '' is not one of: " + inverse_method_names());
        setup.method = o->method.empty() ? InverseMethod::cache
                                         : usage_checked([&] { return parse_inverse_method(o->method); });  // lists the names
        InverseMethod method = setup.method;
        if (!o->mlp.empty() && method != InverseMethod::mlp)
            throw UsageError("--mlp applies to --method mlp only (give --method mlp, or drop --mlp)");
        setup.table_path = o->table;
        setup.mlp_path = o->mlp;
        setup.refine = usage_checked([&] { return parse_cache_refine(o->refine, "--refine"); });
        if (!(o->unoccluded >= 0 && o->unoccluded < 1))  // CLI::Range lets NaN through
            throw UsageError("--unoccluded-prior " + std::to_string(o->unoccluded) + " is outside [0, 1) (default 0.5)");
        if (o->refine != "untrusted" && method != InverseMethod::cache && method != InverseMethod::mlp)
            throw UsageError("--refine applies to --method cache and mlp only");
        if (unoccluded_opt->count() > 0 && method == InverseMethod::mlp)
            throw UsageError("--unoccluded-prior applies to --method flann and cache (the MLP learnt its own)");
        setup.inverse.prior_source = usage_checked([&] { return parse_prior_source(o->prior); });
        const ExposureChoice exposure =
            o->exposure.empty() ? ExposureChoice{} : usage_checked([&] { return parse_exposure(o->exposure); });
        if (!image && (!o->mask.empty() || !o->layer.empty() || !o->previews.empty() || !o->ocio_config.empty() ||
                       !o->output_colorspace.empty() || o->layout != "multi"))
            throw UsageError("--mask, --layer, --previews, --ocio-config, --output-colorspace and --layout apply to an "
                             "input image only (not to --rgb-csv)");
        // A --colorspace / --output-colorspace the config lacks: a usage error before any image
        // is read (opening the config itself is a runtime matter: a file).
        if (image && (!o->colorspace.empty() || !o->output_colorspace.empty())) {
            const auto config = open_working_config(o->ocio_config);
            for (const std::string* space : {&o->colorspace, &o->output_colorspace})
                if (!space->empty()) usage_checked([&] { return config->canonical_name(*space); });
        }
        {
            // Before any work: -o naming an input would destroy it (an image, table, cache, weights).
            const std::string table_path = o->table.empty() ? default_table_path() : o->table;
            const std::string mlp_path = o->mlp.empty() ? mlp_path_for(table_path) : o->mlp;
            std::vector<std::string> sources = {o->rgb_csv, o->mask, table_path, cache_path_for(table_path), mlp_path};
            sources.insert(sources.end(), o->images.begin(), o->images.end());
            refuse_output_over_inputs({o->output}, sources);
        }
        if (!o->previews.empty()) prepare_previews_dir(o->previews);
        if (unoccluded_opt->count() > 0) setup.inverse.unoccluded_override = o->unoccluded;
        setup.progress = !o->quiet;

        if (!image) {
            ColorSpaceConverter converter;
            const std::string space = o->colorspace.empty() ? kWorkingColorSpace : o->colorspace;
            const std::string src = usage_checked([&] { return converter.canonical_name(space); });  // lists the names
            RgbCsv in = read_rgb_csv(o->rgb_csv);
            std::vector<float> working = in.rgb;
            if (src != converter.canonical_name(kWorkingColorSpace))
                converter.convert_rgb(working.data(), working.size() / 3, src, kWorkingColorSpace);
            // Default method: the cache when the table's cache file is usable (same answers as
            // for images, and a colour in a trusted cell needs no fit), else flann (no build).
            // Colours only: no method reads the spectra, and the output has none.
            InverterTables tables;
            tables.forward = std::make_shared<const ForwardMap>(load_colour_table(setup.table_path));
            if (o->method.empty()) {
                tables.inverse = std::make_shared<const InverseMap>(tables.forward, setup.inverse);
                if (auto c = load_cache_if_usable(*tables.inverse, o->table))
                    tables.cache = std::make_shared<const RgbCache>(std::move(*c));
                else
                    setup.method = InverseMethod::flann;
            }
            const auto inverter = make_inverter(setup, tables);
            double gain = exposure.gain;
            if (exposure.automatic) {
                ExposureHistogram h;
                add_to_exposure_histogram(*gamut_ceiling_for(*inverter, true), working.data(), working.size() / 3, h);
                gain = report_auto_exposure(h, o->quiet);
            }
            apply_exposure(working.data(), working.size() / 3, gain);
            std::string text = invert_csv(*inverter, in, working);
            // The gain travels with the parameters (a comment line: forward --params-csv reads on).
            if (!o->exposure.empty()) {
                char line[64];
                std::snprintf(line, sizeof line, "# skinspace:exposure %.6g\n", gain);
                text = line + text;
            }
            write_file_atomically(o->output, text);
            return;
        }

        set_exr_threads(omp_get_max_threads());
        TextureInvertOptions opt;
        opt.color_space = o->colorspace;
        opt.ocio_config = o->ocio_config;
        opt.output_color_space = o->output_colorspace;
        opt.layer = o->layer;
        opt.mask_path = o->mask;
        opt.table_path = o->table.empty() ? default_table_path() : o->table;
        opt.strip_rows = o->strip_rows;
        opt.progress = !o->quiet;
        opt.exr.compression = o->compression;
        opt.exr.zip_level = o->zip_level;
        opt.half_params = !o->full_float;
        // Expand the patterns and open every input first: a bad image fails before the table and
        // cache are loaded, which then serve every tile.
        const std::vector<BatchInput> inputs = expand_inputs(o->images);
        const bool per_map = o->layout == "per-map";
        // per-map: each output is a folder; the maps go through a multi-layer file inside it.
        std::string out_arg = o->output;
        while (per_map && out_arg.size() > 1 && out_arg.back() == '/') out_arg.pop_back();
        std::vector<std::string> outputs;
        if (per_map && inputs.size() == 1) outputs = {out_arg};
        else if (per_map && !has_tile_pattern(out_arg) && out_arg.find("{stem}") == std::string::npos)
            outputs = output_paths(out_arg + "/{stem}", inputs, "");
        else outputs = output_paths(out_arg, inputs, "_maps.exr");
        {
            std::vector<std::string> sources = {o->mask};
            for (const BatchInput& in : inputs) sources.push_back(in.path);
            refuse_output_over_inputs(outputs, sources);
        }
        uint64_t tile_bytes = 0;  // the largest tile's estimate, for the tiles in flight
        for (const BatchInput& in : inputs) {
            const auto probe = open_rgb_image(in.path, o->layer);
            // A strip costs ~470 bytes a pixel (measured: --strip-rows 1048576 on 4096^2, 7.9 GB).
            const double strip_px = double(probe->width()) * double(std::min(o->strip_rows, probe->height()));
            tile_bytes = std::max(tile_bytes, tile_memory_estimate(probe->width(), probe->height(), o->strip_rows,
                                                                   !o->mask.empty()));
            check_memory_budget(uint64_t(strip_px * 512.0),
                                "--strip-rows " + std::to_string(o->strip_rows) + " on an image " +
                                    std::to_string(probe->width()) + " pixels wide",
                                "lower --strip-rows (default 64)", false);
        }
        const auto t_start = std::chrono::steady_clock::now();
        // Colours only, as for the CSV: the maps hold no spectra.
        InverterTables tables;
        tables.forward = std::make_shared<const ForwardMap>(load_colour_table(setup.table_path));
        const auto inverter = make_inverter(setup, tables);
        // The gamut ceiling: for auto (built with the cache if need be), and for the warning
        // when the user chose no gain (only where a cache is at hand).
        const auto ceiling = gamut_ceiling_for(*inverter, exposure.automatic);
        opt.exposure = exposure.gain;
        // One input: what the exposure pass read is kept for the inverse (texture_invert.h).
        PreparedTexture prepared;
        if (exposure.automatic) {
            ExposureHistogram h;
            for (const BatchInput& in : inputs)
                h.merge(texture_exposure_histogram(*ceiling, in.path, opt, inputs.size() == 1 ? &prepared : nullptr));
            opt.exposure = report_auto_exposure(h, o->quiet);
        }
        if (o->exposure.empty()) opt.ceiling = ceiling.get();
        ExposureHistogram seen;  // the skin of every tile at gain 1, for the warning
        BatchTotals total;
        // After the table and cache are loaded: what is left is what the tiles may take.
        const TileConcurrency tiles = tile_concurrency(parallel_tiles, inputs.size(), tile_bytes,
                                                       available_memory_bytes(), omp_get_max_threads());
        if (!o->quiet && inputs.size() > 1 && tiles.in_flight > 1)
            std::fprintf(stderr, "skinspace: %d tiles in flight, %d thread%s each (%s)\n", tiles.in_flight,
                         tiles.threads_per_tile, tiles.threads_per_tile == 1 ? "" : "s", tiles.why.c_str());
        // One tile: invert, previews, per-map split (on a worker thread when tiles run in parallel).
        auto job = [&](size_t t) {
            const std::string multi = per_map ? outputs[t] + "/.all_maps.exr" : outputs[t];
            if (per_map) std::filesystem::create_directories(outputs[t]);
            TextureInvertSummary s = invert_texture(*inverter, inputs[t].path, multi, opt, &prepared);
            if (!o->previews.empty()) {
                try {
                    write_map_previews(multi, inputs.size() > 1 ? o->previews + "/" + stem_of(inputs[t].path) : o->previews);
                } catch (...) {
                    // Previews are part of the output: without them the run failed, so it leaves nothing.
                    if (resolve_output(multi).kind == OutputKind::replace_atomically) std::remove(multi.c_str());
                    throw;
                }
            }
            if (per_map) {
                split_maps_per_layer(multi, outputs[t], o->compression);
                std::filesystem::remove(multi);
            }
            return s;
        };
        // In input order on this thread: the same messages as a sequential run.
        auto report = [&](size_t t, const TextureInvertSummary& s) {
            if (!s.color_warning.empty()) std::fprintf(stderr, "skinspace: warning: %s\n", s.color_warning.c_str());
            total.add(s);
            seen.merge(s.exposure_hist);
            if (!o->quiet)
                print_invert_summary(s, inverse_method_name(method), inputs.size() > 1 ? inputs[t].path + " -> " + outputs[t] : "");
        };
        run_tiles_in_order<TextureInvertSummary>(inputs.size(), tiles.in_flight, tiles.threads_per_tile, job, report);
        if (!o->quiet && inputs.size() > 1) print_batch_total(total, inputs.size(), seconds_since(t_start));
        if (const std::string w = exposure_warning(seen); !w.empty()) std::fprintf(stderr, "skinspace: warning: %s\n", w.c_str());
    });
}

}  // namespace skinspace::cli
