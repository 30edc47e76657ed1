// skinspace invert: RGB albedo (CSV) -> skin parameters + occlusion (CSV).
#include <stdexcept>

#include "color/ocio_convert.h"
#include "commands.h"
#include "core/atomic_file.h"
#include "inverse/maps_csv.h"

namespace skinspace::cli {

void add_invert_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "invert",
        "RGB albedo -> skin parameters and occlusion o (rgb = o * albedo(parameters)), by kNN "
        "over the table colours and a bounded fit through the forward map.\n"
        "Input CSV (header, any column order): r,g,b in --colorspace.\n"
        "Output CSV: r,g,b (as given), melanin,eumelanin_ratio,blood,oxygenation,thickness_um, "
        "occlusion, residual_de00 (CIEDE2000 of the fit), in_gamut (1 = the colour is explained "
        "within 1 dE00; 0 for colours outside the skin gamut, negative or zero channels), and "
        "uncertainty_<name> for the five parameters and occlusion (spread of the parameter "
        "among table colours within ~1 dE00 of the input, natural units).");
    struct Opts {
        std::string table, rgb_csv, output, method = "flann";
        std::string colorspace = kWorkingColorSpace;
        std::string refine = "untrusted";
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("--table", o->table, "table file (default lut/default.h5)");
    cmd->add_option("--rgb-csv", o->rgb_csv, "colour CSV with columns r,g,b")->required();
    cmd->add_option("--colorspace", o->colorspace,
                    "OCIO colour space of the input (default \"Linear Rec.709 (sRGB)\", the working space)");
    cmd->add_option("--method", o->method,
                    "flann (default) | cache: trilinear lookup in the RGB cache <table>.cache (see "
                    "`skinspace build-cache`; built in memory when absent), then the fit from that "
                    "start; colours outside the cache fall back to flann (mlp: not available yet)");
    cmd->add_option("--refine", o->refine,
                    "with --method cache: when to run the fit from the interpolated start: never "
                    "(lookup only, fastest), untrusted (default: in cells whose interpolation failed "
                    "the build's check), always; residual_de00 is the true one in every mode");
    cmd->add_option("-o,--output", o->output, "output CSV (written atomically)")->required();
    cmd->callback([o]() {
        if (o->method == "mlp")
            throw std::invalid_argument("--method mlp is not available yet; use --method flann or cache");
        if (o->method != "flann" && o->method != "cache")
            throw std::invalid_argument("--method '" + o->method + "' is not one of: flann, cache (mlp: not available yet)");
        CacheRefine refine = CacheRefine::untrusted;
        if (o->refine == "never") refine = CacheRefine::never;
        else if (o->refine == "always") refine = CacheRefine::always;
        else if (o->refine != "untrusted")
            throw std::invalid_argument("--refine '" + o->refine + "' is not one of: never, untrusted, always");
        if (o->refine != "untrusted" && o->method != "cache")
            throw std::invalid_argument("--refine applies to --method cache only");
        ColorSpaceConverter converter;
        const std::string src = converter.canonical_name(o->colorspace);  // throws listing the valid names
        RgbCsv in = read_rgb_csv(o->rgb_csv);
        std::vector<float> working = in.rgb;
        if (src != converter.canonical_name(kWorkingColorSpace))
            converter.convert_rgb(working.data(), working.size() / 3, src, kWorkingColorSpace);
        InverseMap inverse(std::make_shared<const ForwardMap>(load_map_table(o->table)));
        if (o->method == "cache") {
            RgbCache cache = load_or_build_cache(inverse, o->table);
            write_file_atomically(o->output, invert_csv(inverse, cache, refine, in, working));
        } else {
            write_file_atomically(o->output, invert_csv(inverse, in, working));
        }
    });
}

}  // namespace skinspace::cli
