// libFuzzer target: the measured-spectra CSV reader (color/spectra_csv.h read_spectra_csv,
// the files users bring to `skinspace report`) and under it the CSV table parser
// (core/csv_table.h) in both of its modes. A std::exception is the expected refusal;
// anything else is a bug.
#include <cstdint>
#include <exception>
#include <string>

#include "color/spectra_csv.h"
#include "core/csv_table.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = skinspace::fuzz::scratch_path("spectra.csv");
    skinspace::fuzz::write_file(path, data, size);
    try {
        skinspace::MeasuredSpectra m = skinspace::read_spectra_csv(path);
        (void)m.rows();
    } catch (const std::exception&) {
    }
    std::string text(reinterpret_cast<const char*>(data), size);
    for (bool strict : {true, false}) {
        skinspace::CsvReadOptions o;
        o.allow_empty_cells = !strict;
        o.require_increasing_x = strict;
        try {
            skinspace::parse_csv_table(text, "fuzz.csv", o);
        } catch (const std::exception&) {
        }
    }
    return 0;
}
