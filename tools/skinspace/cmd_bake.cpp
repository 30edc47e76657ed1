// Placeholder until the bake command lands.
#include "commands.h"

namespace skinspace::cli {
void add_bake_command(CLI::App& app) { app.add_subcommand("bake", "(not yet implemented)"); }
}  // namespace skinspace::cli
