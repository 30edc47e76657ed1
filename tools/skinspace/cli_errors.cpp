#include "cli_errors.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <H5public.h>
#include <OpenColorIO/OpenColorABI.h>
#include <OpenEXR/OpenEXRConfig.h>
#include <OpenImageIO/oiioversion.h>
#include <Eigen/Core>

#include "color/illuminant.h"
#include "core/checksum.h"
#include "core/paths.h"
#include "inverse/rgb_cache.h"
#include "table/table_io.h"

namespace skinspace::cli {

size_t edit_distance(const std::string& a, const std::string& b) {
    // Optimal string alignment distance: a typo is usually one slip (swap, miss, extra key).
    const size_t n = a.size(), m = b.size();
    std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
    for (size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (size_t i = 1; i <= n; ++i)
        for (size_t j = 1; j <= m; ++j) {
            const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    return d[n][m];
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
    std::string best;
    size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
    for (const std::string& c : candidates) {
        const size_t d = edit_distance(word, c);
        if (d < best_d || (d == best_d && !best.empty() && c < best)) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

namespace {

std::vector<std::string> command_names(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
    names.push_back("help");
    return names;
}

std::vector<std::string> flag_names(const CLI::App& cmd) {
    std::vector<std::string> names;
    for (const CLI::Option* opt : cmd.get_options()) {
        for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
        for (const std::string& s : opt->get_snames()) names.push_back("-" + s);
    }
    return names;
}

const CLI::App* find_command(const CLI::App& app, const std::string& name) {
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        if (sub->get_name() == name) return sub;
    return nullptr;
}

std::string one_line(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

}  // namespace

std::string usage_error_message(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
    // The command: the first argument that does not start with '-'.
    int cmd_at = 0;
    for (int i = 1; i < argc; ++i)
        if (argv[i][0] != '-') {
            cmd_at = i;
            break;
        }
    if (cmd_at == 0) return one_line(e.what()) + " (commands: run `skinspace help`)";
    const std::string word = argv[cmd_at];
    const CLI::App* cmd = find_command(app, word);
    if (!cmd) {
        const std::string near = closest_match(word, command_names(app));
        return "unknown command '" + word + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?") +
               " (run `skinspace help` for the list)";
    }
    for (int i = cmd_at + 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg.size() < 2 || arg[0] != '-' || arg == "--") continue;
        if (const auto eq = arg.find('='); eq != std::string::npos) arg = arg.substr(0, eq);
        const auto flags = flag_names(*cmd);
        if (arg.rfind("--", 0) == 0 ? std::find(flags.begin(), flags.end(), arg) != flags.end()
                                    : std::find(flags.begin(), flags.end(), arg.substr(0, 2)) != flags.end())
            continue;
        if (arg.size() > 1 && std::isdigit(static_cast<unsigned char>(arg[1]))) continue;  // a negative number
        const std::string near = closest_match(arg, flags);
        return "unknown option '" + arg + "' for '" + word + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?") +
               " (run `skinspace help " + word + "`)";
    }
    return word + ": " + one_line(e.what()) + " (run `skinspace help " + word + "`)";
}

void check_illuminant_names(const std::vector<std::string>& names, const std::string& option) {
    if (names.empty()) return;
    const std::vector<std::string> valid = illuminant_names();
    auto lower = [](std::string s) {
        for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
        return s;
    };
    for (const std::string& name : names) {
        if (std::any_of(valid.begin(), valid.end(), [&](const std::string& v) { return lower(v) == lower(name); })) continue;
        std::string list;
        for (const std::string& v : valid) list += (list.empty() ? "" : ", ") + v;
        const std::string near = closest_match(name, valid);
        throw UsageError(option + " '" + name + "' is not a known illuminant" +
                         (near.empty() ? "" : "; did you mean '" + near + "'?") + " (valid: " + list + ")");
    }
}

void check_tone_options(const SkinOptics& optics, const SkinParams& p, const std::vector<double>& wavelengths_nm) {
    usage_checked([&] { optics.check_params(p); });  // only compares the values with the model's ranges
    for (double l : wavelengths_nm)
        if (!(l >= optics.min_wavelength_nm() && l <= optics.max_wavelength_nm()))
            usage_checked([&] { optics.check_wavelength(l); });  // throws the range message
    for (double l : wavelengths_nm) optics.check_wavelength(l);  // the model's own data (runtime)
}

int run_help(CLI::App& app, int argc, char** argv) {
    if (argc <= 2) {
        std::fputs(app.help().c_str(), stdout);
        return 0;
    }
    const std::string word = argv[2];
    if (const CLI::App* cmd = find_command(app, word)) {
        std::fputs(cmd->help().c_str(), stdout);
        return 0;
    }
    const std::string near = closest_match(word, command_names(app));
    std::fprintf(stderr, "skinspace: error: unknown command '%s'%s (run `skinspace help` for the list)\n", word.c_str(),
                 near.empty() ? "" : ("; did you mean '" + near + "'?").c_str());
    return kExitUsageError;
}

std::string version_text() {
    std::ostringstream o;
    o << "skinspace " << version_string() << "\n";
    const std::string table = default_table_path();
    std::error_code ec;
    if (!std::filesystem::exists(table, ec)) {
        o << "table: " << table << " (missing)\n";
    } else {
        // Only what the identity hashes is read (and verified): `skinspace info` verifies every
        // dataset.
        try {
            const uint64_t id = read_table_identity(table);
            const uint64_t bytes = std::filesystem::file_size(table, ec);
            o << "table: " << table << " (id " << hex64(id) << ", " << (ec ? 0 : bytes) << " bytes)\n";
        } catch (const std::exception& e) {
            o << "table: " << table << " (unusable: " << e.what() << ")\n";
        }
    }
    o << "libraries: OpenColorIO " << OCIO_VERSION << ", OpenEXR " << OPENEXR_VERSION_STRING << ", OpenImageIO "
      << OIIO_VERSION_STRING << ", HDF5 " << H5_VERS_MAJOR << "." << H5_VERS_MINOR << "." << H5_VERS_RELEASE
      << ", Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << ", CLI11 "
      << CLI11_VERSION;  // CLI11 adds the final newline
    return o.str();
}

}  // namespace skinspace::cli
