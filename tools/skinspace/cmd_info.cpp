// skinspace info: what a table holds and whether it is intact.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "commands.h"
#include "core/paths.h"
#include "inverse/inverse_map.h"
#include "table/table_info.h"

namespace skinspace::cli {

void add_info_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("info", "Show a table's grid, ranges, wavelengths, walks, provenance and checksum status");
    struct Opts {
        std::string table;
        bool json = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("table", o->table, "table file (default lut/default.h5)");
    cmd->add_flag("--json", o->json, "machine-readable JSON on stdout");
    cmd->callback([o]() {
        std::string path = o->table.empty() ? default_table_path() : o->table;
        std::error_code ec;
        if (!std::filesystem::exists(path, ec))
            throw std::runtime_error("table '" + path + "' does not exist (bake one with `skinspace bake`, or give the "
                                     "path of an existing .h5)");
        TableInfo info = inspect_table(path);
        std::fputs((o->json ? table_info_json(info) : table_info_text(info)).c_str(), stdout);
        // The inverse's default prior comes from the table's model ([skin_prior]); say which.
        if (!o->json && info.intact)
            std::printf("inverse prior (invert --prior table): %s\n",
                        describe_prior(info.table, PriorSource::table).c_str());
        if (!info.intact) throw std::runtime_error(info.problem);
    });
}

}  // namespace skinspace::cli
