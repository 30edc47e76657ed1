#pragma once
// How the skinspace CLI reports what went wrong, and the exit status it returns:
//   0  success
//   1  runtime error: what only the files or the machine can tell: an input that is missing,
//      unreadable, damaged or over its size limit, bad values inside a file (a CSV, a TOML, a
//      table, maps), an output that cannot be written or is one of the inputs, OCIO or a disk
//      failing, not enough memory
//   2  usage error: what the command line alone shows to be wrong: an unknown command or flag, a
//      missing or extra argument, a value of the wrong type, out of its range or not one of the
//      choices (--method nope, --exposure -0.5, --colorspace NotASpace), options that conflict
//      or do not apply (--mlp without --method mlp)
// Either way the message is one line on stderr, "skinspace: error: ...". Unknown commands and
// flags get a did-you-mean suggestion (edit distance <= max(2, length / 3)).
//
// Errors found by a command after parsing are exceptions; main() maps UsageError to 2 and any
// other std::exception to 1. Library code never throws UsageError: the library cannot know
// whether a string came from the command line or from a file, so the command says so, by
// throwing UsageError itself or by wrapping the library call that parses an option's text in
// usage_checked().
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "physics/skin_optics.h"

namespace skinspace::cli {

inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitUsageError = 2;

// A bad command-line value or combination found after parsing (exit kExitUsageError).
class UsageError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

// Runs f() and returns its result; any std::exception it throws (bad_alloc aside) is rethrown
// as a UsageError with the same message. Only for calls whose sole input is an option's text
// (a parser, a name looked up in an already opened config): never around a call that reads
// a file, whose failures are runtime errors.
template <typename F>
decltype(auto) usage_checked(F&& f) {
    try {
        return f();
    } catch (const UsageError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        throw UsageError(e.what());
    }
}

// Levenshtein distance (insert, delete, substitute, transpose of neighbours = 1).
size_t edit_distance(const std::string& a, const std::string& b);
// The candidate nearest to `word`, or "" when none is close enough.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

// Throws UsageError naming `option` and the valid names when a name is not one of the shipped
// illuminants (case-insensitive, as load_illuminant); a missing data file stays a runtime error.
void check_illuminant_names(const std::vector<std::string>& names, const std::string& option);

// The tone and wavelengths given on the command line (simulate, absorption) against the
// model's ranges: UsageError when one is outside. What the model file itself gets wrong (an
// anisotropy outside (-1, 1) at a wavelength) stays a runtime error.
void check_tone_options(const SkinOptics& optics, const SkinParams& p, const std::vector<double>& wavelengths_nm);

// The one-line message (without the "skinspace: error: " prefix) for a parse error, with a
// suggestion where argv names an unknown command or flag.
std::string usage_error_message(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv);

// `skinspace help [command]`: prints the help of the app or the command to stdout; returns the
// exit status (kExitUsageError with one error line for an unknown command).
int run_help(CLI::App& app, int argc, char** argv);

// The text of `skinspace --version`: the version, the default table (path and identity, or why
// it is unusable) and the library versions it was built with.
std::string version_text();

}  // namespace skinspace::cli
