// skinspace: biophysical skin parameters <-> RGB albedo <-> spectral reflectance.
// Thin front end: parse, call the library, report. Library code throws; only this exits.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <unistd.h>

#include "cli_errors.h"
#include "commands.h"
#include "core/paths.h"

namespace {

// OpenMP's idle threads busy-wait by default (libgomp: ~300,000 spins at every barrier), which
// takes the cores the EXR writer and compression threads need: an image inversion on 2 cores
// ran 1.7x slower (2048^2, 8.3 s vs 4.8 s with OMP_WAIT_POLICY=passive; tools/bench/
// udim_batch_tool, perf: a third of the capture run's CPU in libgomp's spin). libgomp reads
// the policy when it is loaded, before main, so the image commands set it and re-execute
// themselves once. A user's own OMP_WAIT_POLICY is kept; if the re-execution fails the
// command runs as it is. `invert --rgb-csv` too: one colour ran 0.29 s without the
// re-execution against 0.25 s with it (the spinning thread took +50 ms of CPU on the loaded
// 2 cores; the second start costs ~0.02 s; tools/bench/cli_startup_tool, issue 13).
void prefer_passive_openmp_wait(int argc, char** argv) {
    static const char* const kImageCommands[] = {"invert", "reconstruct", "edit", "demo"};
    if (argc < 2 || std::getenv("OMP_WAIT_POLICY")) return;
    bool image_command = false;
    for (const char* c : kImageCommands) image_command |= std::strcmp(argv[1], c) == 0;
    if (!image_command) return;
    if (::setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
    ::execv("/proc/self/exe", argv);  // returns only on failure
}

}  // namespace

int main(int argc, char** argv) {
    prefer_passive_openmp_wait(argc, argv);
    CLI::App app{"skinspace: a biophysical space of skin tones (spectra 380-1000 nm, "
                 "RGB albedo, parameter maps)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", [] { return skinspace::cli::version_text(); });
    app.footer("Run `skinspace help COMMAND` for a command's options.\n"
               "Exit status: 0 success; 1 runtime error (what only the files or the machine show: an input missing, "
               "unreadable, damaged or too large, bad values inside a file, an output that cannot be written or is an "
               "input, not enough memory); 2 usage error (what the command line alone shows: an unknown command or "
               "option, a missing, malformed or out-of-range value, a choice not offered, options that conflict or do "
               "not apply). Errors are one line on stderr: `skinspace: error: ...`.");
    skinspace::cli::add_color_command(app);
    skinspace::cli::add_absorption_command(app);
    skinspace::cli::add_simulate_command(app);
    skinspace::cli::add_bake_command(app);
    skinspace::cli::add_merge_command(app);
    skinspace::cli::add_info_command(app);
    skinspace::cli::add_forward_command(app);
    skinspace::cli::add_invert_command(app);
    skinspace::cli::add_build_cache_command(app);
    skinspace::cli::add_reconstruct_command(app);
    skinspace::cli::add_edit_command(app);
    skinspace::cli::add_demo_command(app);
    skinspace::cli::add_report_command(app);
    skinspace::cli::add_train_mlp_command(app);
    skinspace::cli::add_calibrate_command(app);
    if (argc >= 2 && std::string(argv[1]) == "help") return skinspace::cli::run_help(app, argc, argv);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        std::fflush(stdout);
        std::fprintf(stderr, "skinspace: error: %s\n", skinspace::cli::usage_error_message(app, e, argc, argv).c_str());
        return skinspace::cli::kExitUsageError;
    } catch (const skinspace::cli::UsageError& e) {  // a bad value or combination found after parsing
        std::fflush(stdout);
        std::fprintf(stderr, "skinspace: error: %s\n", e.what());
        return skinspace::cli::kExitUsageError;
    } catch (const std::exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "skinspace: error: %s\n", e.what());
        return skinspace::cli::kExitRuntimeError;
    }
    return 0;
}
