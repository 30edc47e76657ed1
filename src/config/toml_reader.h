#pragma once
// Strict reading of skinspace TOML files (model.toml, bake configs).
//
// Every read names its key; at the end `finish()` fails on any key that was never read, so a
// typo ("thicknes_um") is an error, not a silently ignored setting. Messages have the form
//   "FILE:LINE:COLUMN: key 'section.key' = VALUE: WHAT (valid range ...)"
// Not thread-safe (tracks visited keys); use one reader per file.
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
}
}  // namespace toml

namespace skinspace {

struct Quantity {
    double value = 0;
    std::string unit, source;
};

class TomlReader {
public:
    // Parses the file; throws std::runtime_error "FILE:LINE:COL: syntax error ..." or
    // "FILE: cannot open" when it is missing.
    static TomlReader from_file(const std::string& path);
    static TomlReader from_string(const std::string& text, const std::string& name);
    ~TomlReader();
    TomlReader(TomlReader&&) noexcept;

    const std::string& path() const { return m_path; }
    std::string directory() const;  // of path(), for relative table paths

    bool has(const std::string& key) const;  // dotted key, e.g. "water.enabled"
    // { value, unit, source } table; the unit must equal `unit`; value in [min, max].
    Quantity quantity(const std::string& key, const std::string& unit, double min, double max);
    double number(const std::string& key, double min, double max);
    long long integer(const std::string& key, long long min, long long max);
    bool boolean(const std::string& key);
    std::string string(const std::string& key, const std::vector<std::string>& allowed = {});
    std::vector<double> numbers(const std::string& key, double min, double max);
    // { min, max, unit, source } range; min < max, both inside [lo, hi].
    std::pair<double, double> range(const std::string& key, const std::string& unit, double lo,
                                    double hi);
    // Marks a whole sub-table as read (its contents are checked by someone else).
    void mark_read(const std::string& key);

    // Throws if any key of the file was never read, naming each one with its position.
    void finish() const;

    [[noreturn]] void fail(const std::string& key, const std::string& what) const;

private:
    TomlReader() = default;
    const toml::node* find(const std::string& key) const;
    const toml::node& require(const std::string& key) const;
    std::string where(const toml::node* node) const;

    std::string m_path;
    std::unique_ptr<toml::table> m_root;
    std::set<std::string> m_read;
};

}  // namespace skinspace
