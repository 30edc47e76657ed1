// skinspace forward: skin parameters (CSV) -> colour and, optionally, spectrum (CSV).
#include "commands.h"
#include "core/atomic_file.h"
#include "forward/forward_map.h"
#include "inverse/maps_csv.h"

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
        std::string table, params_csv, output;
        bool spectrum = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("--table", o->table, "table file (default lut/default.h5)");
    cmd->add_option("--params-csv", o->params_csv, "parameter CSV (see above)")->required();
    cmd->add_flag("--spectrum", o->spectrum, "add one reflectance column R_<nm> per wavelength");
    cmd->add_option("-o,--output", o->output, "output CSV (written atomically)")->required();
    cmd->callback([o]() {
        ParamsCsv in = read_params_csv(o->params_csv);
        ForwardMap forward(load_map_table(o->table));
        write_file_atomically(o->output, forward_csv(forward, in, o->spectrum));
    });
}

}  // namespace skinspace::cli
