#include "image/udim.h"

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>
#include <stdexcept>

namespace skinspace {

namespace fs = std::filesystem;

namespace {

// The first tile token in `s`: its position, length, the regex its value matches, and the
// sort key of a value.
struct Token {
    size_t pos = std::string::npos, len = 0;
    std::string text, value_regex;
};

Token find_token(const std::string& s) {
    Token best;
    auto consider = [&](size_t pos, size_t len, const std::string& re) {
        if (pos != std::string::npos && pos < best.pos) best = {pos, len, s.substr(pos, len), re};
    };
    consider(s.find("<UDIM>"), 6, "(1[0-9]{3}|[2-9][0-9]{3})");
    consider(s.find("<UVTILE>"), 8, "u[0-9]+_v[0-9]+");
    static const std::regex printf_re("%(0([1-9]))?d");
    std::smatch m;
    if (std::regex_search(s, m, printf_re)) {
        const std::string re = m[2].matched ? "[0-9]{" + m[2].str() + "}" : "[0-9]+";
        consider(size_t(m.position(0)), size_t(m.length(0)), re);
    }
    if (const size_t h = s.find('#'); h != std::string::npos) {
        size_t e = h;
        while (e < s.size() && s[e] == '#') ++e;
        consider(h, e - h, "[0-9]{" + std::to_string(e - h) + "}");
    }
    return best;
}

std::string regex_escape(const std::string& s) {
    static const std::string special = R"(\^$.|?*+()[]{}-)";
    std::string o;
    for (char c : s) {
        if (special.find(c) != std::string::npos) o += '\\';
        o += c;
    }
    return o;
}

// Sort key of a tile value: numbers numerically; u<U>_v<V> by v then u (UDIM order).
std::pair<long, long> tile_key(const std::string& v) {
    if (!v.empty() && v[0] == 'u') {
        const size_t us = v.find("_v");
        return {std::stol(v.substr(us + 2)), std::stol(v.substr(1, us - 1))};
    }
    return {std::stol(v), 0};
}

std::string stem_of(const std::string& path) { return fs::path(path).stem().string(); }

}  // namespace

bool has_tile_pattern(const std::string& arg) { return find_token(fs::path(arg).filename().string()).pos != std::string::npos; }

namespace {
// The path through its links, for telling two names of one file apart; a path that cannot be
// resolved (a link loop) stands for itself, and its reader then says what is wrong with it.
std::string canonical_or_self(const std::string& path) {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(path, ec);
    return ec ? fs::path(path).lexically_normal().string() : c.string();
}
}  // namespace

std::vector<BatchInput> expand_inputs(const std::vector<std::string>& args) {
    std::vector<BatchInput> out;
    for (const std::string& arg : args) {
        const fs::path p(arg);
        const std::string name = p.filename().string();
        const Token t = find_token(name);
        if (t.pos == std::string::npos) {
            out.push_back({arg, arg, "", ""});
            continue;
        }
        const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
        const std::regex re(regex_escape(name.substr(0, t.pos)) + "(" + t.value_regex + ")" +
                            regex_escape(name.substr(t.pos + t.len)));
        std::vector<std::pair<std::pair<long, long>, BatchInput>> found;
        std::error_code ec;
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            const std::string f = it->path().filename().string();
            std::smatch m;
            if (!std::regex_match(f, m, re)) continue;
            const std::string file = p.has_parent_path() ? (p.parent_path() / f).string() : f;
            found.push_back({tile_key(m[1].str()), {file, arg, t.text, m[1].str()}});
        }
        if (ec)
            throw std::runtime_error("cannot list '" + dir.string() + "' for the pattern '" + arg + "': " + ec.message());
        if (found.empty())
            throw std::runtime_error("no file matches '" + arg + "' in '" + dir.string() + "' (" + t.text +
                                     " stands for " +
                                     (t.text == "<UDIM>"     ? "a UDIM number 1001-9999"
                                      : t.text == "<UVTILE>" ? "u<U>_v<V>, e.g. u1_v1"
                                                             : "digits") +
                                     ")");
        std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        for (auto& f : found) out.push_back(std::move(f.second));
    }
    std::set<std::string> seen;
    for (const BatchInput& in : out)
        if (!seen.insert(canonical_or_self(in.path)).second)
            throw std::invalid_argument("'" + in.path + "' is given twice (directly or through a pattern)");
    return out;
}

std::string output_path(const std::string& output, const BatchInput& in, bool batch, const std::string& default_suffix) {
    std::error_code ec;
    const bool dir = (!output.empty() && output.back() == '/') || fs::is_directory(output, ec);
    if (dir) return (fs::path(output) / (stem_of(in.path) + default_suffix)).string();
    std::string o = output;
    bool varies = false;
    auto replace_all = [&](const std::string& what, const std::string& with) {
        for (size_t at = o.find(what); at != std::string::npos; at = o.find(what, at + with.size())) {
            o.replace(at, what.size(), with);
            varies = true;
        }
    };
    replace_all("{stem}", stem_of(in.path));
    replace_all("{tile}", in.tile);
    const Token t = find_token(fs::path(o).filename().string());
    if (t.pos != std::string::npos) {
        if (in.token.empty())
            throw std::invalid_argument("output '" + output + "' has the tile token " + t.text + " but the input '" +
                                        in.path + "' is not a tile pattern (give e.g. 'face.<UDIM>.exr')");
        const std::string& value = in.tile;  // <UDIM> in, %04d out: the same digits
        const size_t at = o.size() - fs::path(o).filename().string().size() + t.pos;
        o.replace(at, t.len, value);
        varies = true;
    }
    if (batch && !varies)
        throw std::invalid_argument("several inputs but one output '" + output +
                                    "': give an output folder (out/), a pattern with the input's tile token "
                                    "(maps.<UDIM>.exr) or {stem} (out/{stem}_maps.exr)");
    return o;
}

std::vector<std::string> output_paths(const std::string& output, const std::vector<BatchInput>& inputs,
                                      const std::string& default_suffix) {
    // A folder named with a trailing '/' is created (the outputs go inside it).
    if (!output.empty() && output.back() == '/') fs::create_directories(output);
    std::vector<std::string> outs;
    std::set<std::string> seen, in_paths;
    for (const BatchInput& in : inputs) in_paths.insert(canonical_or_self(in.path));
    for (const BatchInput& in : inputs) {
        outs.push_back(output_path(output, in, inputs.size() > 1, default_suffix));
        const std::string c = canonical_or_self(outs.back());
        if (!seen.insert(c).second)
            throw std::invalid_argument("two inputs would both be written to '" + outs.back() +
                                        "': use {stem} or the tile token in the output");
        if (in_paths.count(c))  // the same words as core/output_policy.h's check of every command
            throw std::runtime_error("output '" + outs.back() + "' is the same file as input '" + in.path +
                                     "'; writing it would destroy the input: give another output path with -o");
    }
    return outs;
}

}  // namespace skinspace
