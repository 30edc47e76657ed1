#pragma once
// How the skinspace CLI reports what went wrong, and the exit status it returns:
//   0  success
//   1  runtime error: a file that cannot be read or written, a bad table, a value that the
//      command checks after parsing (e.g. --method hsv), an OCIO failure
//   2  usage error: an unknown command or flag, a missing or extra argument, a value of the
//      wrong type or out of its range (what the parser itself detects)
// Either way the message is one line on stderr, "skinspace: error: ...". Unknown commands and
// flags get a did-you-mean suggestion (edit distance <= max(2, length / 3)).
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace skinspace::cli {

inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitUsageError = 2;

// Levenshtein distance (insert, delete, substitute, transpose of neighbours = 1).
size_t edit_distance(const std::string& a, const std::string& b);
// The candidate nearest to `word`, or "" when none is close enough.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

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
