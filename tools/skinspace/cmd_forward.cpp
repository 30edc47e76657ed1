// skinspace forward: skin parameters (CSV) -> colour and, optionally, spectrum (CSV).
#include "cli_errors.h"
#include "commands.h"
#include "core/output_policy.h"
#include "forward/forward_map.h"
#include "inverse/forward_csv_stream.h"
#include "inverse/maps_csv.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "core/paths.h"
#include "mlp/skin_mlp.h"
#include <cmath>

namespace skinspace::cli {

void add_forward_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "forward",
        "Skin parameters -> colour by interpolating a baked table.\n"
        "Input CSV (header, any column order): melanin,eumelanin_ratio,blood,oxygenation,"
        "thickness_um[,occlusion].\n"
        "Output CSV: the input columns + X,Y,Z,L,a,b (D65, CIE 1931 2-degree), r_lin,g_lin,b_lin "
        "(linear Rec.709/sRGB) and clamped (1 = a parameter was outside the table's ranges and "
        "was clamped to them); with --spectrum also R_<nm>, the reflectance per table wavelength. "
        "With occlusion o (in [0, 1]) colour and spectrum are o * albedo.");
    struct Opts {
        std::string table, params_csv, output, method = "table", mlp;
        bool spectrum = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("--table", o->table, "table file (default lut/default.h5)");
    cmd->add_option("--params-csv", o->params_csv, "parameter CSV (see above)")->required();
    cmd->add_flag("--spectrum", o->spectrum, "add one reflectance column R_<nm> per wavelength");
    cmd->add_option("--method", o->method,
                    "table (default): 5-D multilinear interpolation of the table; mlp: the compact network's decoder "
                    "(weights --mlp; colour from its ln RGB head, spectrum from its PCA head)");
    cmd->add_option("--mlp", o->mlp, "with --method mlp: weights file (default <table stem>_mlp.bin, e.g. lut/default_mlp.bin)");
    cmd->add_option("-o,--output", o->output, "output CSV (written atomically)")->required();
    cmd->callback([o]() {
        if (o->method != "table" && o->method != "mlp")
            throw UsageError("--method '" + o->method + "' is not one of: table, mlp");
        if (!o->mlp.empty() && o->method != "mlp")
            throw UsageError("--mlp applies to --method mlp only (give --method mlp, or drop --mlp)");
        const std::string table_path = o->table.empty() ? default_table_path() : o->table;
        refuse_output_over_inputs({o->output}, {o->params_csv, table_path, o->mlp.empty() ? mlp_path_for(table_path) : o->mlp});
        ParamsCsv in = read_params_csv(o->params_csv);
        ForwardMap forward(load_map_table(o->table));
        if (o->method == "table") {
            write_forward_csv(forward, in, o->spectrum, o->output);  // in blocks of rows: memory bounded
            return;
        }
        const SkinMlp mlp = SkinMlp::load(o->mlp.empty() ? mlp_path_for(table_path) : o->mlp, &forward.table());
        std::vector<float> ln_rgb;  // one block's (forward_csv_stream.h): memory bounded like the table path
        write_forward_csv(
            in, mlp.wavelengths_nm, forward.white_xyz(), o->spectrum,
            [&](size_t b, size_t e, ForwardColor* colors, float* spectra) {
                const size_t n = e - b;
                ln_rgb.resize(3 * n);
                mlp.decode_params(in.params.data() + b, n, ln_rgb.data(), spectra);
                for (size_t i = 0; i < n; ++i) {
                    ForwardColor& c = colors[i];
                    c.rgb_linear = Eigen::Vector3d(std::exp(ln_rgb[3 * i]), std::exp(ln_rgb[3 * i + 1]),
                                                   std::exp(ln_rgb[3 * i + 2]));
                    c.xyz = linear_srgb_to_xyz(c.rgb_linear);
                    c.lab = xyz_to_lab(c.xyz, forward.white_xyz());
                    // Clamped exactly as the table path decides it (the decoder clamps into the same box).
                    WarpedParams u = forward.to_warped(in.params[b + i]);
                    c.clamped = forward.clamp_warped(u);
                }
            },
            o->output);
    });
}

}  // namespace skinspace::cli
