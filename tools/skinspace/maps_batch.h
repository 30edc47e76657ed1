#pragma once
// The input side every maps command (reconstruct, edit) shares: expand the inputs (several
// files or tile patterns), name the outputs, refuse an output that is an input before any
// work, open every maps file before the table loads, then per file check its table id
// (maps_check.h) and run `render`, printing the checks' warnings as one line each.
#include <cstdio>
#include <string>
#include <vector>

#include "core/output_policy.h"
#include "core/paths.h"
#include "image/exr_layers.h"
#include "image/map_layers.h"
#include "image/maps_check.h"
#include "image/udim.h"
#include "inverse/maps_csv.h"

namespace skinspace::cli {

struct MapsBatch {
    std::vector<std::string> maps;   // inputs or patterns, as given
    std::string output, table;      // -o, --table ("" = default)
    std::string default_suffix;     // output name per input when -o is a folder, e.g. "_albedo.exr"
    std::vector<std::string> other_inputs;  // files besides the maps that -o must not replace (a mask)
    bool force_table = false;
    const char* invalid_note = "";  // what happened to invalid pixels, for the warning line
};

// render(forward, input, output) -> MapsValidity.
template <typename Render>
void run_maps_batch(const MapsBatch& b, Render&& render) {
    const std::string table_path = b.table.empty() ? default_table_path() : b.table;
    const std::vector<BatchInput> inputs = expand_inputs(b.maps);
    const std::vector<std::string> outputs = output_paths(b.output, inputs, b.default_suffix);
    std::vector<std::string> sources = b.other_inputs;
    sources.push_back(table_path);
    for (const BatchInput& in : inputs) sources.push_back(in.path);
    refuse_output_over_inputs(outputs, sources);  // before any work
    for (const BatchInput& in : inputs) require_maps_layers(LayeredExrReader(in.path));  // before the table loads
    const ForwardMap forward(load_map_table(b.table));
    for (size_t t = 0; t < inputs.size(); ++t) {
        // Maps of another table would be rendered with the wrong spectra: refused before work.
        const std::string table_note =
            check_maps_table(LayeredExrReader(inputs[t].path), forward.table(), table_path, b.force_table);
        if (!table_note.empty()) std::fprintf(stderr, "skinspace: warning: %s\n", table_note.c_str());
        const MapsValidity v = render(forward, inputs[t].path, outputs[t]);
        const std::string bad = v.warning(inputs[t].path, b.invalid_note);
        if (!bad.empty()) std::fprintf(stderr, "skinspace: warning: %s\n", bad.c_str());
    }
}

}  // namespace skinspace::cli
