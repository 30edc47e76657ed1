// Placeholder until the info command lands.
#include "commands.h"

namespace skinspace::cli {
void add_info_command(CLI::App& app) { app.add_subcommand("info", "(not yet implemented)"); }
}  // namespace skinspace::cli
