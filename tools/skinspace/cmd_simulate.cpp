// Placeholder until the simulate command lands.
#include "commands.h"

namespace skinspace::cli {
void add_simulate_command(CLI::App& app) { app.add_subcommand("simulate", "(not yet implemented)"); }
}  // namespace skinspace::cli
