// Placeholder until the color command lands.
#include "commands.h"

namespace skinspace::cli {
void add_color_command(CLI::App& app) { app.add_subcommand("color", "(not yet implemented)"); }
}  // namespace skinspace::cli
