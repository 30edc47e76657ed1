#include "core/csv_table.h"
#include "core/format.h"
#include "core/input_limits.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace skinspace {
namespace {

std::string trim(const std::string& s) {
    size_t b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    size_t e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

// Cells separated by ',', each trimmed; a cell may be quoted ("a, b" or "say ""x""", the
// spreadsheet convention), its quotes removed. A quote left open runs to the end of the line.
std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::string cell;
    bool quoted = false, was_quoted = false;
    for (size_t i = 0; i <= line.size(); ++i) {
        const char c = i < line.size() ? line[i] : ',';
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                cell += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else if (i < line.size()) {
                cell += c;
            } else {
                quoted = false;  // unterminated: take the rest as the cell
                out.push_back(cell);
            }
            continue;
        }
        if (c == ',') {
            out.push_back(was_quoted ? cell : trim(cell));
            cell.clear();
            was_quoted = false;
        } else if (c == '"' && trim(cell).empty()) {
            cell.clear();
            quoted = was_quoted = true;
        } else {
            cell += c;
        }
    }
    return out;
}

[[noreturn]] void fail(const std::string& path, int line, int col, const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                             ": " + what);
}

}  // namespace

size_t CsvTable::column(const std::string& name) const {
    for (size_t j = 1; j < names.size(); ++j)
        if (names[j] == name) return j - 1;
    std::string have;
    for (size_t j = 1; j < names.size(); ++j) have += (j > 1 ? ", " : "") + names[j];
    throw std::runtime_error(path + ": no column named '" + name + "' (columns: " + have + ")");
}

CsvTable parse_csv_table(const std::string& text, const std::string& path,
                         const CsvReadOptions& options) {
    CsvTable t;
    t.path = path;
    // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first column's name.
    std::istringstream in(text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? text.substr(3) : text);
    std::string raw;
    int line_no = 0;
    while (std::getline(in, raw)) {
        ++line_no;
        std::string line = trim(raw);
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cells = split(line);
        if (t.names.empty()) {
            std::set<std::string> seen;
            for (size_t j = 0; j < cells.size(); ++j) {
                if (cells[j].empty())
                    fail(path, line_no, int(j) + 1, "empty column name in the header row");
                if (!seen.insert(cells[j]).second)
                    fail(path, line_no, int(j) + 1, "duplicate column name '" + cells[j] + "'");
            }
            if (cells.size() < 2)
                fail(path, line_no, 1,
                     "header needs an abscissa column and at least one data column, got '" +
                         line + "'");
            t.names = cells;
            t.header_line = line_no;
            t.columns.assign(cells.size() - 1, {});
            continue;
        }
        if (cells.size() != t.names.size())
            fail(path, line_no, int(std::min(cells.size(), t.names.size())) + 1,
                 "row has " + std::to_string(cells.size()) + " cells, header has " +
                     std::to_string(t.names.size()));
        for (size_t j = 0; j < cells.size(); ++j) {
            double v = std::numeric_limits<double>::quiet_NaN();
            if (cells[j].empty()) {
                if (j == 0) fail(path, line_no, 1, "empty " + t.names[0] + " cell");
                if (!options.allow_empty_cells)
                    fail(path, line_no, int(j) + 1,
                         "empty cell in column '" + t.names[j] + "' (a value is required)");
            } else {
                char* end = nullptr;
                errno = 0;
                v = std::strtod(cells[j].c_str(), &end);
                if (end == cells[j].c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
                    fail(path, line_no, int(j) + 1,
                         "'" + cells[j] + "' in column '" + t.names[j] +
                             "' is not a finite number");
            }
            if (j == 0) {
                if (options.require_increasing_x && !t.x.empty() && !(v > t.x.back()))
                    fail(path, line_no, 1,
                         t.names[0] + " " + cells[0] + " does not increase (previous row " +
                             format_number(t.x.back(), 9) + "); rows must be sorted, no duplicates");
                t.x.push_back(v);
            } else {
                t.columns[j - 1].push_back(v);
            }
        }
        t.line_of_row.push_back(line_no);
    }
    if (t.names.empty()) fail(path, std::max(line_no, 1), 1, "empty file: no header row");
    if (t.x.empty()) fail(path, t.header_line, 1, "no data rows after the header");
    return t;
}

CsvTable read_csv_table(const std::string& path, const CsvReadOptions& options) {
    // Bounded (core/input_limits.h) and "-" = stdin; the messages keep the "path:line:col" form.
    std::string text;
    try {
        text = read_input_text(path, InputKind::csv);
    } catch (const std::exception& e) {
        const std::string what = e.what();
        throw std::runtime_error(what.rfind(path + ":", 0) == 0 ? path + ":0:0:" + what.substr(path.size() + 1) : what);
    }
    return parse_csv_table(text, path == "-" ? "<stdin>" : path, options);
}

}  // namespace skinspace
