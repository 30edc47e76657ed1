#pragma once
// Reading numeric CSV tables: the layout of config/data/*.csv and of the measured-spectra
// files users bring (first column = abscissa, e.g. wavelength_nm; header row of names;
// optional leading '#' comment lines; empty cell = not measured).
//
// Errors: every problem throws std::runtime_error whose message starts with
// "FILE:LINE:COLUMN: " (1-based; column = field index) and names the offending text, so a
// user can open the file at the spot. Thread-safety: free functions, no shared state.
#include <limits>
#include <string>
#include <vector>

namespace skinspace {

struct CsvTable {
    std::string path;                         // as given, for messages
    std::vector<std::string> names;           // header, names[0] is the abscissa column
    std::vector<double> x;                    // first column, one per data row
    std::vector<std::vector<double>> columns; // columns[j][i] = value of names[j+1] at x[i]
                                              // (NaN where the cell is empty)
    std::vector<int> line_of_row;             // 1-based file line of each data row
    int header_line = 0;                      // 1-based file line of the header

    // Column index (into `columns`) of a named column; throws naming the file and the names
    // available when it is missing.
    size_t column(const std::string& name) const;
};

struct CsvReadOptions {
    bool allow_empty_cells = false;  // true for measured spectra (gaps), false for physics tables
    bool require_increasing_x = true; // strictly increasing abscissa (no duplicates)
};

// Reads a CSV file. Throws std::runtime_error "path:line:col: what" on: a missing or unreadable
// file, an empty file (no header), a header with an empty or duplicate name, a row with the wrong
// number of cells, a non-numeric or non-finite cell, an empty abscissa cell, an empty cell when
// not allowed, and (if required) a non-increasing abscissa.
CsvTable read_csv_table(const std::string& path, const CsvReadOptions& options = {});

// Same, from text already in memory (`path` only names it in messages).
CsvTable parse_csv_table(const std::string& text, const std::string& path,
                         const CsvReadOptions& options = {});

}  // namespace skinspace
