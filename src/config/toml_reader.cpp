#include "config/toml_reader.h"
#include "core/input_limits.h"
#include "core/format.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

namespace skinspace {
namespace {

std::string range_text(double lo, double hi) { return "[" + format_number(lo, 9) + ", " + format_number(hi, 9) + "]"; }

void collect_leaves(const toml::table& t, const std::string& prefix,
                    std::vector<std::pair<std::string, const toml::node*>>& out) {
    for (auto&& [k, v] : t) {
        std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        out.push_back({key, &v});
        if (auto* sub = v.as_table()) collect_leaves(*sub, key, out);
    }
}

}  // namespace

TomlReader::~TomlReader() = default;
TomlReader::TomlReader(TomlReader&&) noexcept = default;

TomlReader TomlReader::from_string(const std::string& text, const std::string& name) {
    TomlReader r;
    r.m_path = name;
    try {
        r.m_root = std::make_unique<toml::table>(toml::parse(text, name));
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        throw std::runtime_error(name + ":" + std::to_string(b.line) + ":" +
                                 std::to_string(b.column) + ": TOML syntax error: " +
                                 std::string(e.description()));
    }
    return r;
}

TomlReader TomlReader::from_file(const std::string& path) {
    return from_string(read_input_text(path, InputKind::toml), path);  // bounded, "-" = stdin
}

std::string TomlReader::directory() const {
    auto p = std::filesystem::path(m_path).parent_path();
    return p.empty() ? std::string(".") : p.string();
}

std::string TomlReader::where(const toml::node* node) const {
    if (!node) return m_path;
    const auto& b = node->source().begin;
    return m_path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column);
}

const toml::node* TomlReader::find(const std::string& key) const {
    const toml::node* node = m_root.get();
    std::stringstream ss(key);
    std::string part;
    while (std::getline(ss, part, '.')) {
        auto* t = node ? node->as_table() : nullptr;
        if (!t) return nullptr;
        node = t->get(part);
    }
    return node;
}

void TomlReader::fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(where(find(key)) + ": key '" + key + "': " + what);
}

const toml::node& TomlReader::require(const std::string& key) const {
    const toml::node* n = find(key);
    if (!n) throw std::runtime_error(m_path + ": missing key '" + key + "' (required; see config/model.toml for the full list)");
    return *n;
}

bool TomlReader::has(const std::string& key) const { return find(key) != nullptr; }

double TomlReader::number(const std::string& key, double min, double max) {
    const toml::node& n = require(key);
    m_read.insert(key);
    std::optional<double> v = n.value<double>();
    if (!v || !n.is_number()) fail(key, "expected a number, valid range " + range_text(min, max));
    if (!std::isfinite(*v) || *v < min || *v > max)
        fail(key, "value " + format_number(*v, 9) + " is outside the valid range " + range_text(min, max));
    return *v;
}

long long TomlReader::integer(const std::string& key, long long min, long long max) {
    const toml::node& n = require(key);
    m_read.insert(key);
    if (!n.is_integer())
        fail(key, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    long long v = *n.value<long long>();
    if (v < min || v > max)
        fail(key, "value " + std::to_string(v) + " is outside the valid range [" +
                      std::to_string(min) + ", " + std::to_string(max) + "]");
    return v;
}

bool TomlReader::boolean(const std::string& key) {
    const toml::node& n = require(key);
    m_read.insert(key);
    if (!n.is_boolean()) fail(key, "expected true or false");
    return *n.value<bool>();
}

std::string TomlReader::string(const std::string& key, const std::vector<std::string>& allowed) {
    const toml::node& n = require(key);
    m_read.insert(key);
    if (!n.is_string()) fail(key, "expected a string");
    std::string v = *n.value<std::string>();
    if (!allowed.empty()) {
        bool ok = false;
        std::string list;
        for (auto& a : allowed) {
            ok = ok || a == v;
            list += (list.empty() ? "" : ", ") + a;
        }
        if (!ok) fail(key, "value '" + v + "' is not one of: " + list);
    }
    return v;
}

std::vector<double> TomlReader::numbers(const std::string& key, double min, double max) {
    const toml::node& n = require(key);
    m_read.insert(key);
    auto* arr = n.as_array();
    if (!arr) fail(key, "expected an array of numbers");
    std::vector<double> out;
    for (auto& e : *arr) {
        auto v = e.value<double>();
        if (!v || !e.is_number()) fail(key, "every element must be a number");
        if (!std::isfinite(*v) || *v < min || *v > max)
            fail(key, "element " + format_number(*v, 9) + " is outside the valid range " + range_text(min, max));
        out.push_back(*v);
    }
    return out;
}

Quantity TomlReader::quantity(const std::string& key, const std::string& unit, double min,
                              double max) {
    const toml::node& n = require(key);
    m_read.insert(key);
    if (!n.is_table())
        fail(key, "expected { value = ..., unit = \"" + unit + "\", source = \"...\" }");
    Quantity q;
    q.value = number(key + ".value", min, max);
    q.unit = string(key + ".unit");
    if (q.unit != unit) fail(key + ".unit", "unit '" + q.unit + "' is wrong, expected '" + unit + "'");
    q.source = string(key + ".source");
    return q;
}

std::pair<double, double> TomlReader::range(const std::string& key, const std::string& unit,
                                            double lo, double hi) {
    require(key);
    m_read.insert(key);
    double a = number(key + ".min", lo, hi);
    double b = number(key + ".max", lo, hi);
    if (!(a < b))
        fail(key, "inverted or empty range: min " + format_number(a, 9) + " must be below max " + format_number(b, 9));
    std::string u = string(key + ".unit");
    if (u != unit) fail(key + ".unit", "unit '" + u + "' is wrong, expected '" + unit + "'");
    string(key + ".source");
    return {a, b};
}

void TomlReader::mark_read(const std::string& key) {
    const toml::node* n = find(key);
    if (!n) return;
    m_read.insert(key);
    if (auto* t = n->as_table()) {
        std::vector<std::pair<std::string, const toml::node*>> leaves;
        collect_leaves(*t, key, leaves);
        for (auto& [k, v] : leaves) m_read.insert(k);
    }
}

void TomlReader::finish() const {
    std::vector<std::pair<std::string, const toml::node*>> leaves;
    collect_leaves(*m_root, "", leaves);
    std::string problems;
    int count = 0;
    for (auto& [k, v] : leaves) {
        if (m_read.count(k)) continue;
        if (v->is_table()) {
            // A table is fine when something inside it was read.
            bool any = false;
            for (auto& r : m_read) any = any || r.rfind(k + ".", 0) == 0;
            if (any) continue;
        }
        problems += (count ? "; " : "") + where(v) + ": unknown key '" + k + "'";
        ++count;
    }
    if (count)
        throw std::runtime_error(problems + (count > 1 ? " (" + std::to_string(count) + " unknown keys)" : "") +
                                 " — check the spelling against config/model.toml / config/default.toml");
}

}  // namespace skinspace
