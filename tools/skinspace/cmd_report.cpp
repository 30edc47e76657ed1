// `skinspace report gamut|similarity|metamerism`: compute a report in the library
// (src/report), write every number to report.json, draw the HTML with matplotlib.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_errors.h"
#include "commands.h"
#include "core/output_policy.h"
#include "core/paths.h"
#include "core/atomic_file.h"
#include "image/exr_layers.h"
#include "image/maps_spectra.h"
#include "report/gamut_report.h"
#include "report/html_render.h"
#include "report/metamerism_report.h"
#include "report/similarity_report.h"

namespace skinspace::cli {
namespace {

struct ReportOptions {
    std::string kind, table, output;
    std::vector<std::string> spectra, maps;
    bool quiet = false;
};

// At most 3 notes of a set on stderr, then a count: a CSV of 500 spectra used to print 500.
void print_notes(const std::string& set, const std::vector<std::string>& notes, bool quiet) {
    if (quiet) return;
    for (size_t i = 0; i < notes.size() && i < 3; ++i) std::fprintf(stderr, "note: %s\n", notes[i].c_str());
    if (notes.size() > 3)
        std::fprintf(stderr, "note: %s: %zu more notes (listed in the report)\n", set.c_str(), notes.size() - 3);
}

constexpr const char* kDescription = R"(Reports on the skin space against measured spectra.

  gamut       CIELAB (D65, 2-degree) of the table vs each measured set: L*-b* and a*-b*
              planes with the table's density, coverage (share inside the table gamut, an
              occupancy grid of 1 dE*ab voxels closed by one voxel; share within dE00 1 of a
              table colour), ITA histogram. --spectra optional.
  similarity  per measured spectrum: the closest table spectrum and the spectrum recovered
              from its RGB through the inverse; RMS over 380-780 nm and over the measured
              range up to 1000 nm, GFC, spectral angle; worst cases. --spectra required.
  metamerism  recovered vs measured spectra under D65, A, FL2, FL7, FL11, LED-B1..B5 (dE00 and
              the CIE special metamerism index, multiplicative correction, dE00), and table
              pairs matching under D65 (dE00 <= 0.5) that separate under the others.

Spectra: CSV, first column wavelength_nm, one column per spectrum (reflectance 0-1), any
grid, empty cell = not measured (see `skinspace color --help` for the filling rule).
Output: -o report.html (self-contained, figures embedded, opens offline) and report.json
beside it with every number shown. Figures need python3 with matplotlib (Debian:
python3-matplotlib); SKINSPACE_PYTHON picks the interpreter. --maps adds the spectra of a maps
EXR (from `skinspace invert IMAGE`) as one more set: up to 2000 in-gamut pixels on a grid,
o * R(params) through the forward map.)";

void run(const ReportOptions& o) {
    std::vector<std::string> inputs = o.spectra;
    inputs.insert(inputs.end(), o.maps.begin(), o.maps.end());
    inputs.push_back(o.table.empty() ? default_table_path() : o.table);
    if (o.kind == "similarity" && o.spectra.empty() && o.maps.empty())
        throw UsageError("report similarity needs measured spectra: --spectra A.csv [B.csv ...] (or --maps M.exr)");
    refuse_output_over_inputs({o.output, report_json_path(o.output)}, inputs);
    const auto t0 = std::chrono::steady_clock::now();
    for (const std::string& m : o.maps) LayeredExrReader probe(m);  // a bad maps file fails early
    // Everything that can fail cheaply is checked before the table is loaded: the user's
    // inputs first, then the plotting environment.
    std::vector<MeasuredSet> sets;
    for (const std::string& path : o.spectra) sets.push_back(load_measured_set(path));
    const std::string python = find_plot_python();
    for (size_t i = 0; i < sets.size(); ++i) print_notes(o.spectra[i], sets[i].spectra.notes, o.quiet);
    const ReportTable table = load_report_table(o.table);
    for (const std::string& m : o.maps) {
        MeasuredSet set;
        set.spectra = spectra_from_maps(*table.forward, m);
        set.label = std::filesystem::path(m).stem().string() + " (maps)";
        set.measured_min_nm = set.spectra.wavelength_nm.front();
        set.measured_max_nm = set.spectra.wavelength_nm.back();
        print_notes(m, set.spectra.notes, o.quiet);
        set.spectra.notes.clear();  // nothing was filled (the report lists filled spectra from the notes)
        sets.push_back(std::move(set));
    }
    std::unique_ptr<InverseMap> inverse;
    if (!sets.empty() && o.kind != "gamut") inverse = std::make_unique<InverseMap>(table.forward);
    nlohmann::json j;
    if (o.kind == "gamut") j = gamut_report(table, sets);
    else if (o.kind == "similarity") j = similarity_report(table, *inverse, sets);
    else j = metamerism_report(table, inverse.get(), sets);
    const double compute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["timing_s"] = {{"compute", compute_s}};
    const std::string json_path = report_json_path(o.output);
    write_file_atomically(json_path, j.dump(1) + "\n");
    render_report_html(python, json_path, o.output);
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o.quiet)
        std::fprintf(stderr, "report %s: %s and %s (compute %.1f s, total %.1f s)\n", o.kind.c_str(), o.output.c_str(),
                     json_path.c_str(), compute_s, total_s);
}

}  // namespace

void add_report_command(CLI::App& app) {
    auto o = std::make_shared<ReportOptions>();
    CLI::App* sub = app.add_subcommand("report", "gamut / spectral-similarity / metamerism report (HTML + JSON)");
    sub->description(kDescription);
    sub->add_option("kind", o->kind, "gamut | similarity | metamerism")
        ->required()
        ->check(CLI::IsMember({"gamut", "similarity", "metamerism"}));
    sub->add_option("--table", o->table, "table file (default lut/default.h5)");
    sub->add_option("--spectra", o->spectra, "measured spectra CSV files, one set each");
    sub->add_option("--maps", o->maps, "maps EXR files (skinspace invert IMAGE): their spectra as one more set each");
    sub->add_option("-o,--output", o->output, "output HTML; the JSON goes beside it (.json)")->required();
    sub->add_flag("-q,--quiet", o->quiet, "no notes or summary on stderr (errors still print)");
    sub->callback([o] { run(*o); });
}

}  // namespace skinspace::cli
