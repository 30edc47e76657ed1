// Placeholder until the merge command lands.
#include "commands.h"

namespace skinspace::cli {
void add_merge_command(CLI::App& app) { app.add_subcommand("merge", "(not yet implemented)"); }
}  // namespace skinspace::cli
