#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself on the app.
// Handlers throw on error; main() prints "skinspace: error: ..." and exits non-zero.
#include <CLI/CLI.hpp>

namespace skinspace::cli {

void add_color_command(CLI::App& app);
void add_absorption_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_bake_command(CLI::App& app);
void add_merge_command(CLI::App& app);  // in cmd_bake.cpp
void add_info_command(CLI::App& app);
void add_forward_command(CLI::App& app);
void add_invert_command(CLI::App& app);
void add_build_cache_command(CLI::App& app);
void add_reconstruct_command(CLI::App& app);
void add_edit_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_train_mlp_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);  // cmd_calibrate.cpp

}  // namespace skinspace::cli
