// Issue 17's acceptance matrix, regenerated: every command x every hostile input kind (missing,
// empty, a directory, a /dev/zero node, a FIFO with no writer, NUL bytes, a lone BOM, truncated,
// huge / NaN / Inf numbers, wrong columns, symlink loops, over a size limit, ...), every hostile
// output (an input, a link to one, a missing folder, a directory, a full device) and bad option
// values, generated here with their inputs. Each case asserts:
//   - the exit status: 2 for what the command line alone gets wrong, 1 for what the files or the
//     machine get wrong, 0 for the accepted cases (tools/skinspace/cli_errors.h);
//   - stderr: one line "skinspace: error: ..." naming the bad input (or the stated needle); for
//     accepted cases only the stated warning, if any;
//   - the case folder's files and bytes unchanged (inputs intact, no output or temporary left;
//     accepted cases may add only their stated outputs);
//   - peak RSS within a bound over the CLI's own start-up footprint (and, outside ASan, an
//     absolute one).
// Each group is one ctest test (TEST_P), so `ctest -j` spreads the matrix (635 cases; Release
// here: 51 s wall with -j2 at load average 5.5 on 2 cores, 48 s CPU). Only the groups that need
// a real table bake one: the tiny table of tests/support/safety.h's bake_tiny_table, without its
// RGB cache (image inversions here use --method flann), with maps and MLP weights made from it.
// Cases fail before any large work by design; a hang guard kills a case after
// kHangGuardSeconds so that a regression fails instead of blocking CI.
// Debugging: $SKINSPACE_MATRIX_VERBOSE=1 prints one line per case, $SKINSPACE_MATRIX_ONLY=TEXT
// runs the cases whose id contains TEXT.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "image/exr_layers.h"
#include "support/safety.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::slurp;

constexpr int kHangGuardSeconds = 120;  // not a timing assertion: a hung case fails instead of blocking
// Every case fails (or succeeds) before any large work. The bound holds the ~95 MB that
// OpenImageIO adds when it opens a PNG or JPEG (its plugins and their libraries); what the issue
// saw unbounded was 1-6 GB.
#if defined(__SANITIZE_ADDRESS__)
// Under ASan a freed block stays resident in the allocator's quarantine (quarantine_size_mb,
// 256 MB by default) and every block carries redzones, so a case that allocates and frees well
// within the bound peaks up to 256 MB higher (measured: model-file cases of simulate +210 MB,
// an accepted tiny bake +350 MB over start-up); an unbounded read (GBs) still fails.
constexpr long kRssOverStartKb = (192 + 256) * 1024;
#else
constexpr long kRssOverStartKb = 192 * 1024;
#endif
#if !defined(__SANITIZE_ADDRESS__)
constexpr long kRssAbsoluteKb = 256 * 1024;  // not under ASan: its shadow memory adds tens of MB
#endif

std::string q(const std::string& s) { return "'" + s + "'"; }

void write(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// ---------------------------------------------------------------------------------------------
// One case and where it runs.

struct Ctx {
    std::string dir;    // the case's own folder (snapshotted)
    std::string table;  // the tiny table ("" in groups without one: a path that is never loaded)
    std::string maps;   // a maps EXR made from it ("" without a table)
    std::string f(const std::string& name) const { return dir + "/" + name; }
};

struct Case {
    std::string id;
    std::function<std::string(const Ctx&)> args;  // shell text after the binary
    int exit_code = 1;
    std::string needle;  // error: in the one line; exit 0: in a warning line ("" = none required)
    std::function<void(const Ctx&)> make;  // the hostile input (common files are made for every case)
    std::vector<std::string> outputs;      // what an accepted case may add
    std::string env;                       // e.g. SKINSPACE_MAX_CSV_MB=0.00001
    bool root_only = false, non_root_only = false;
    bool stdout_ok = false;  // info prints what it could read of a damaged table, then fails
};

struct Group {
    std::string name;
    bool needs_table = false;
    std::vector<Case> cases;
};

// ---------------------------------------------------------------------------------------------
// Common good inputs of every case folder.

const char* kParams = "melanin,eumelanin_ratio,blood,oxygenation,thickness_um\n0.05,0.7,0.02,0.75,100\n0.1,0.5,0.05,0.6,80\n";
const char* kRgb = "r,g,b\n0.4,0.25,0.18\n0.3,0.2,0.15\n";

std::vector<std::string> spectra_lines() {
    std::vector<std::string> l = {"wavelength_nm,a"};
    for (int nm = 380; nm <= 780; nm += 20) l.push_back(std::to_string(nm) + ",0.4");
    return l;
}

std::string bake_config() {
    return "[bake]\nmodel = \"" + testing::root() + "/config/model.toml\"\nseed = 5\n"
           "walks = 2000\npca_components = 4\nwavelengths = \"380:1000:40\"\n"
           "[grid.melanin]\nnodes = 3\nwarp = \"cbrt\"\n[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
           "[grid.blood]\nnodes = 3\nwarp = \"quartic_root\"\n[grid.oxygenation]\nnodes = 2\nwarp = \"linear\"\n"
           "[grid.thickness_um]\nnodes = 2\nwarp = \"sqrt\"\n";
}

// config/model.toml with its data paths made absolute, so a copy works from any folder.
std::string model_config() {
    std::string s = slurp(testing::root() + "/config/model.toml");
    const std::string from = "table = \"data/", to = "table = \"" + testing::root() + "/config/data/";
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
    return s;
}

void write_face_exr(const std::string& path) {
    const int w = 8, h = 6;
    std::vector<float> r(size_t(w) * h, 0.35f), g(r.size(), 0.2f), b(r.size(), 0.15f);
    LayeredExrWriter wr(path, {0, 0, w - 1, h - 1}, {{"R"}, {"G"}, {"B"}});
    wr.write_rows(h, {r.data(), g.data(), b.data()});
    wr.commit();
}

// An 8-bit image by OpenImageIO (PNG, JPEG by the extension).
void write_8bit(const std::string& path, int w, int h) {
    std::vector<unsigned char> px(size_t(w) * h * 3);
    for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<unsigned char>(90 + (i * 37) % 120);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out) << OIIO::geterror();
    ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
    out->close();
}

uint32_t crc32(const unsigned char* p, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return ~c;
}

// A valid PNG whose IHDR (with a correct CRC) claims width x height: a 70-byte file that asks a
// naive reader for gigabytes.
void write_png_claiming(const std::string& path, uint32_t width, uint32_t height) {
    write_8bit(path, 4, 4);
    std::string s = slurp(path);
    auto put32 = [&](size_t at, uint32_t v) {
        for (int i = 0; i < 4; ++i) s[at + i] = char((v >> (24 - 8 * i)) & 0xFF);
    };
    put32(16, width);
    put32(20, height);
    put32(29, crc32(reinterpret_cast<const unsigned char*>(s.data()) + 12, 17));
    write(path, s);
}

void populate(const Ctx& c) {
    write(c.f("p.csv"), kParams);
    write(c.f("rgb.csv"), kRgb);
    std::string s;
    for (const auto& l : spectra_lines()) s += l + "\n";
    write(c.f("s.csv"), s);
    write(c.f("bake.toml"), bake_config());
    write_face_exr(c.f("face.exr"));
}

// ---------------------------------------------------------------------------------------------
// Hostile input kinds. Each makes `bad` (a path in the case folder) from the slot's good bytes.

struct Kind {
    using Make = std::function<void(const std::string& bad, const std::string& good)>;
    Kind(std::string n, Make m, std::string env = "", bool root = false, std::string need = "")
        : name(std::move(n)), make(std::move(m)), env_limit(std::move(env)), root_only(root), needle(std::move(need)) {}
    std::string name;
    Make make;
    std::string env_limit;  // "" or the case's environment (a limit set below the file's size)
    bool root_only = false;
    std::string needle;     // "" = the bad file's name
};

bool make_node(const std::string& path, int major, int minor) {
    return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(major, minor)) == 0;
}

std::string random_bytes(size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::string s(n, '\0');
    for (char& ch : s) ch = char(rng() & 0xFF);
    s[n / 2] = '\0';  // at least one NUL
    return s;
}

// Kinds every input slot gets.
std::vector<Kind> common_kinds(const std::string& limit_variable) {
    return {
        {"missing", [](const std::string&, const std::string&) {}},
        {"empty", [](const std::string& b, const std::string&) { write(b, ""); }},
        {"directory", [](const std::string& b, const std::string&) { fs::create_directory(b); }},
        {"dev_zero", [](const std::string& b, const std::string&) { ASSERT_TRUE(make_node(b, 1, 5)); }, "", true},
        {"fifo_no_writer", [](const std::string& b, const std::string&) { ASSERT_EQ(::mkfifo(b.c_str(), 0644), 0); }},
        {"nul_bytes", [](const std::string& b, const std::string& g) { write(b, g.substr(0, g.size() / 2) + std::string(1, '\0') + g.substr(g.size() / 2)); }},
        {"random_bytes", [](const std::string& b, const std::string&) { write(b, random_bytes(4096, 7)); }},
        {"dangling_symlink", [](const std::string& b, const std::string&) { fs::create_symlink("nowhere", b); }},
        {"symlink_loop", [](const std::string& b, const std::string&) {
             fs::create_symlink(fs::path(b).filename().string() + ".2", b);
             fs::create_symlink(fs::path(b).filename(), b + ".2");
         }},
        // 2 MiB against a limit of 1 MiB, which every other input of a case (shipped data, the
        // tiny table, the good files) stays under.
        {"over_size_limit", [](const std::string& b, const std::string& g) { write(b, g + std::string(2 << 20, '\n')); },
         limit_variable + "=1"},
    };
}

Kind truncated_half() {
    return {"truncated_half", [](const std::string& b, const std::string& g) { write(b, g.substr(0, g.size() / 2)); }};
}

// Text slots (CSV, TOML) add content damage at the first data line.
struct TextSlot {
    std::string name, ext, limit_variable;
    std::vector<std::string> lines;  // good content
    size_t data_line = 1;            // the line the damage goes to
    std::function<std::string(const Ctx&, const std::string& bad)> args;
};

std::string join(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines) s += l + "\n";
    return s;
}

std::vector<Kind> text_kinds(const TextSlot& slot) {
    std::vector<Kind> k = common_kinds(slot.limit_variable);
    // Replaces the last value of the slot's data line (CSV: the last field; TOML: after '=').
    auto with_value = [slot](const std::string& value) {
        return [slot, value](const std::string& b, const std::string&) {
            std::vector<std::string> l = slot.lines;
            std::string& line = l[slot.data_line];
            const size_t at = slot.ext == "csv" ? line.rfind(',') : line.find('=');
            line = line.substr(0, at + 1) + (slot.ext == "csv" ? "" : " ") + value;
            write(b, join(l));
        };
    };
    auto with_lines = [](std::function<std::string(std::vector<std::string>)> edit, std::vector<std::string> lines) {
        return [edit, lines](const std::string& b, const std::string&) { write(b, edit(lines)); };
    };
    const std::vector<std::string> l = slot.lines;
    const size_t d = slot.data_line;
    // (No truncation for CSV: a CSV cut anywhere is a valid shorter CSV, or one with an empty
    // cell, which means "not measured".)
    if (slot.ext != "csv") k.push_back(truncated_half());
    k.push_back({"lone_bom", [](const std::string& b, const std::string&) { write(b, "\xEF\xBB\xBF"); }});
    k.push_back({"value_huge", with_value("1e999")});
    k.push_back({"value_nan", with_value("nan")});
    k.push_back({"value_inf", with_value("-inf")});
    k.push_back({"value_text", with_value(slot.ext == "csv" ? "abc" : "\"abc\"")});
    if (slot.ext == "csv") {
        k.push_back({"header_only", with_lines([](auto v) { return v[0] + "\n"; }, l)});
        k.push_back({"wrong_columns", [](const std::string& b, const std::string&) { write(b, "foo,bar\n1,2\n"); }});
        k.push_back({"short_row", with_lines([d](auto v) { v[d] = v[d].substr(0, v[d].rfind(',')); return join(v); }, l)});
        k.push_back({"long_row", with_lines([d](auto v) { v[d] += ",0.5,0.5"; return join(v); }, l)});
        k.push_back({"unterminated_quote", with_lines([d](auto v) { v[d] = "\"" + v[d]; return join(v); }, l)});
    } else {
        k.push_back({"syntax_error", with_lines([d](auto v) { v[d] = "[[[ = "; return join(v); }, l)});
        k.push_back({"value_negative", with_value("-5")});
        k.push_back({"unknown_key", with_lines([d](auto v) { v.insert(v.begin() + d + 1, "bogus_key = 1"); return join(v); }, l)});
        k.push_back({"duplicate_key", with_lines([d](auto v) { v.insert(v.begin() + d + 1, v[d]); return join(v); }, l)});
    }
    return k;
}

void add_input_cases(Group& g, const std::string& slot_name, const std::string& ext, const std::vector<Kind>& kinds,
                     std::function<std::string(const Ctx&)> good,
                     std::function<std::string(const Ctx&, const std::string& bad)> args) {
    for (const Kind& k : kinds) {
        Case c;
        c.id = slot_name + "/" + k.name;
        const std::string name = "bad." + ext;
        c.args = [args, name](const Ctx& x) { return args(x, x.f(name)); };
        c.make = [k, name, good](const Ctx& x) { k.make(x.f(name), good(x)); };
        c.exit_code = 1;
        c.needle = k.needle.empty() ? name : k.needle;
        c.env = k.env_limit;
        c.root_only = k.root_only;
        g.cases.push_back(std::move(c));
    }
}

// Turns the generated case `id` into an accepted one: exit 0, `warning` in a warning line ("" =
// none required), `outputs` added.
void accept(Group& g, const std::string& id, const std::string& warning, std::vector<std::string> outputs) {
    auto it = std::find_if(g.cases.begin(), g.cases.end(), [&](const Case& c) { return c.id == id; });
    ASSERT_NE(it, g.cases.end()) << id;
    it->exit_code = 0;
    it->needle = warning;
    it->outputs = std::move(outputs);
}

// A command whose reader another command's slot already takes through every kind gets the kinds
// that reach that reader through its own code (the file checks, a damaged or foreign file):
// the matrix stays affordable under ASan (~0.5 s a case) without losing a path.
std::vector<Kind> pick(const std::vector<Kind>& kinds, const std::vector<std::string>& names) {
    std::vector<Kind> k;
    for (const Kind& kind : kinds)
        if (std::find(names.begin(), names.end(), kind.name) != names.end()) k.push_back(kind);
    return k;
}
const std::vector<std::string> kTextPaths = {"missing", "directory", "dev_zero", "fifo_no_writer", "nul_bytes",
                                             "over_size_limit", "value_nan", "wrong_columns", "syntax_error"};
const std::vector<std::string> kBinaryPaths = {"missing", "directory", "dev_zero", "fifo_no_writer",
                                               "nul_bytes", "truncated_half", "other_type"};

void add_text_slot(Group& g, const TextSlot& slot, bool every_kind = true) {
    const std::string good = join(slot.lines);
    const auto kinds = every_kind ? text_kinds(slot) : pick(text_kinds(slot), kTextPaths);
    add_input_cases(g, slot.name, slot.ext, kinds, [good](const Ctx&) { return good; }, slot.args);
}

// ---------------------------------------------------------------------------------------------
// The groups.

const char* kTone = " --melanin 0.05 --eumelanin-ratio 0.7 --blood 0.02 --oxygenation 0.75";

std::string table_or_fake(const Ctx& x) { return x.table.empty() ? x.f("never_loaded.h5") : x.table; }

Group text_inputs() {
    Group g{"TextInputs", false, {}};
    auto T = [](const Ctx& x) { return " --table " + q(table_or_fake(x)); };
    const auto sp = spectra_lines();
    const std::vector<std::string> params = {"melanin,eumelanin_ratio,blood,oxygenation,thickness_um", "0.05,0.7,0.02,0.75,100",
                                             "0.1,0.5,0.05,0.6,80"};
    const std::vector<std::string> rgb = {"r,g,b", "0.4,0.25,0.18", "0.3,0.2,0.15"};
    add_text_slot(g, {"color", "csv", "SKINSPACE_MAX_CSV_MB", sp, 1, [](const Ctx&, const std::string& b) { return "color " + q(b); }});
    add_text_slot(g, {"forward_params", "csv", "SKINSPACE_MAX_CSV_MB", params, 1, [T](const Ctx& x, const std::string& b) {
                          return "forward" + T(x) + " --params-csv " + q(b) + " -o " + q(x.f("o.csv"));
                      }});
    add_text_slot(g, {"invert_rgb", "csv", "SKINSPACE_MAX_CSV_MB", rgb, 1, [T](const Ctx& x, const std::string& b) {
                          return "invert --rgb-csv " + q(b) + T(x) + " -o " + q(x.f("o.csv"));
                      }});
    add_text_slot(g, {"calibrate_spectra", "csv", "SKINSPACE_MAX_CSV_MB", sp, 1, [](const Ctx& x, const std::string& b) {
                          // Accepted spectra would still stop at "fewer than --folds": never a fit.
                          return "calibrate -q --no-effects --walks 100 --bootstrap 0 --folds 2 --spectra " + q(b) +
                                 " -o " + q(x.f("o.toml"));
                      }}, false);
    add_text_slot(g, {"report_spectra", "csv", "SKINSPACE_MAX_CSV_MB", sp, 1, [T](const Ctx& x, const std::string& b) {
                          return "report similarity -q --spectra " + q(b) + T(x) + " -o " + q(x.f("r.html"));
                      }}, false);
    std::vector<std::string> bake;
    {
        std::istringstream s(bake_config());
        for (std::string line; std::getline(s, line);) bake.push_back(line);
    }
    const size_t walks_line = size_t(std::find(bake.begin(), bake.end(), "walks = 2000") - bake.begin());
    add_text_slot(g, {"bake_config", "toml", "SKINSPACE_MAX_TOML_MB", bake, walks_line, [](const Ctx& x, const std::string& b) {
                          return "bake --quiet --config " + q(b) + " -o " + q(x.f("o.h5"));
                      }});
    std::vector<std::string> model;
    {
        std::istringstream s(model_config());
        for (std::string line; std::getline(s, line);) model.push_back(line);
    }
    // The first quantity: `coefficient = { value = ..., unit = ... }`; its value is damaged by
    // replacing the whole right-hand side (a bare value where a table is required is damage too).
    const size_t q_line = size_t(std::find_if(model.begin(), model.end(), [](const std::string& l) {
                                     return l.rfind("coefficient = {", 0) == 0;
                                 }) - model.begin());
    auto tone = std::string(kTone) + " --thickness-um 100 --wavelengths 500";
    add_text_slot(g, {"simulate_model", "toml", "SKINSPACE_MAX_TOML_MB", model, q_line, [tone](const Ctx&, const std::string& b) {
                          return "simulate --walks 100 --model " + q(b) + tone;
                      }});
    add_text_slot(g, {"absorption_model", "toml", "SKINSPACE_MAX_TOML_MB", model, q_line, [](const Ctx&, const std::string& b) {
                          return "absorption --wavelengths 500 --model " + q(b) + kTone;
                      }}, false);
    add_text_slot(g, {"calibrate_model", "toml", "SKINSPACE_MAX_TOML_MB", model, q_line, [](const Ctx& x, const std::string& b) {
                          return "calibrate -q --no-effects --walks 100 --bootstrap 0 --folds 2 --spectra " + q(x.f("s.csv")) +
                                 " --config " + q(b) + " -o " + q(x.f("o.toml"));
                      }}, false);
    return g;
}

// Binary slots: tables, weights, images, maps. Kinds: the common ones, plus a valid file of
// another type.
std::vector<Kind> binary_kinds(const std::string& limit_variable, const std::string& other_file) {
    std::vector<Kind> k = common_kinds(limit_variable);
    k.push_back(truncated_half());
    k.push_back({"text", [](const std::string& b, const std::string&) { write(b, "hello\n"); }});
    k.push_back({"zeros_4k", [](const std::string& b, const std::string&) { write(b, std::string(4096, '\0')); }});
    k.push_back({"other_type", [other_file](const std::string& b, const std::string&) { fs::copy_file(other_file, b); }});
    return k;
}

Group table_inputs(const std::string& face_exr) {
    Group g{"TableInputs", true, {}};
    auto good = [](const Ctx& x) { return slurp(x.table); };
    const auto kinds = binary_kinds("SKINSPACE_MAX_TABLE_MB", face_exr);
    using A = std::function<std::string(const Ctx&, const std::string&)>;
    const std::vector<std::pair<std::string, A>> slots = {
        {"forward", [](const Ctx& x, const std::string& b) { return "forward --table " + q(b) + " --params-csv " + q(x.f("p.csv")) + " -o " + q(x.f("o.csv")); }},
        {"invert_rgb", [](const Ctx& x, const std::string& b) { return "invert --rgb-csv " + q(x.f("rgb.csv")) + " --table " + q(b) + " -o " + q(x.f("o.csv")); }},
        {"invert_image", [](const Ctx& x, const std::string& b) { return "invert -q --method flann " + q(x.f("face.exr")) + " --table " + q(b) + " -o " + q(x.f("m.exr")); }},
        {"build_cache", [](const Ctx& x, const std::string& b) { return "build-cache --resolution 4 --table " + q(b) + " -o " + q(x.f("c.cache")); }},
        {"train_mlp", [](const Ctx& x, const std::string& b) { return "train-mlp -q --samples 64 --batch 16 --table " + q(b) + " -o " + q(x.f("w.bin")); }},
        {"info", [](const Ctx&, const std::string& b) { return "info " + q(b); }},
        {"reconstruct", [](const Ctx& x, const std::string& b) { return "reconstruct -q " + q(x.maps) + " --table " + q(b) + " -o " + q(x.f("a.exr")); }},
        {"edit", [](const Ctx& x, const std::string& b) { return "edit " + q(x.maps) + " --melanin x1.1 --table " + q(b) + " -o " + q(x.f("e.exr")); }},
        {"demo", [](const Ctx& x, const std::string& b) { return "demo -q --size 8 --method flann --table " + q(b) + " -o " + q(x.f("demo")); }},
        {"merge", [](const Ctx& x, const std::string& b) { return "merge " + q(b) + " -o " + q(x.f("o.h5")); }},
    };
    for (const auto& [name, args] : slots) {
        const size_t first = g.cases.size();
        add_input_cases(g, "table_" + name, "h5", name == "forward" ? kinds : pick(kinds, kBinaryPaths), good, args);
        if (name == "info")
            for (size_t i = first; i < g.cases.size(); ++i) g.cases[i].stdout_ok = true;
    }
    // MLP weights (the table is good).
    auto weights_good = [](const Ctx& x) { return slurp(x.f("../w.bin")); };
    const auto wkinds = binary_kinds("SKINSPACE_MAX_WEIGHTS_MB", face_exr);
    add_input_cases(g, "weights_forward", "bin", pick(wkinds, kBinaryPaths), weights_good, [](const Ctx& x, const std::string& b) {
        return "forward --method mlp --mlp " + q(b) + " --table " + q(x.table) + " --params-csv " + q(x.f("p.csv")) + " -o " + q(x.f("o.csv"));
    });
    add_input_cases(g, "weights_invert_rgb", "bin", pick(wkinds, kBinaryPaths), weights_good, [](const Ctx& x, const std::string& b) {
        return "invert --method mlp --mlp " + q(b) + " --table " + q(x.table) + " --rgb-csv " + q(x.f("rgb.csv")) + " -o " + q(x.f("o.csv"));
    });
    return g;
}

Group image_inputs(const std::string& table_file) {
    Group g{"ImageInputs", true, {}};
    auto kinds = binary_kinds("SKINSPACE_MAX_IMAGE_MB", table_file);
    kinds.push_back({"png_header_100000_squared", [](const std::string& b, const std::string&) { write_png_claiming(b, 100000, 100000); }});
    kinds.push_back({"png_header_65535_squared", [](const std::string& b, const std::string&) { write_png_claiming(b, 65535, 65535); }});
    kinds.push_back({"over_pixel_limit", [](const std::string& b, const std::string& g) { write(b, g); }, "SKINSPACE_MAX_IMAGE_MPIXELS=0.00001"});
    auto exr_good = [](const Ctx& x) { return slurp(x.f("face.exr")); };
    auto png_good = [](const Ctx& x) { return slurp(x.f("../face.png")); };
    auto jpg_good = [](const Ctx& x) { return slurp(x.f("../face.jpg")); };
    const std::string inv = "invert -q --method flann ";
    auto T = [](const Ctx& x) { return " --table " + q(x.table); };
    add_input_cases(g, "invert_exr", "exr", kinds, exr_good, [=](const Ctx& x, const std::string& b) { return inv + q(b) + T(x) + " -o " + q(x.f("m.exr")); });
    // Known, not a case yet: a PNG with a byte inserted into its image data fails with the right
    // error and exit 1, but OpenImageIO's PNG reader (2.4, no libpng error callback) lets libpng
    // print its own "libpng error: bad adaptive filter value" line on stderr first.
    std::vector<Kind> png_kinds;
    for (const Kind& k : kinds)
        if (k.name != "nul_bytes" && k.name != "text" && k.name != "zeros_4k") png_kinds.push_back(k);
    add_input_cases(g, "invert_png", "png", png_kinds, png_good, [=](const Ctx& x, const std::string& b) { return inv + q(b) + T(x) + " -o " + q(x.f("m.exr")); });
    // (Per format, the kinds that reach its decoder: opening OpenImageIO's plugins costs ~0.5 s
    // of start-up per case, so the shared file checks are taken by the EXR slot.)
    // JPEG has no checksum: a byte inserted into its entropy-coded data decodes to a damaged
    // picture without a warning from libjpeg (exit 0, undetectable), so it is not a case.
    std::vector<Kind> jpg_kinds;
    for (const Kind& k : kinds)
        if (k.name != "nul_bytes" && k.name != "text" && k.name != "zeros_4k" && k.name != "png_header_65535_squared")
            jpg_kinds.push_back(k);
    add_input_cases(g, "invert_jpg", "jpg", jpg_kinds, jpg_good, [=](const Ctx& x, const std::string& b) { return inv + q(b) + T(x) + " -o " + q(x.f("m.exr")); });
    // Masks: not the pixel limit, which the good image of the same size meets first.
    std::vector<Kind> mask_kinds(kinds.begin(), kinds.end() - 1);
    add_input_cases(g, "invert_mask", "exr", pick(mask_kinds, kBinaryPaths), exr_good, [=](const Ctx& x, const std::string& b) {
        return inv + q(x.f("face.exr")) + " --mask " + q(b) + T(x) + " -o " + q(x.f("m.exr"));
    });
    add_input_cases(g, "edit_mask", "exr", pick(mask_kinds, kBinaryPaths), exr_good, [=](const Ctx& x, const std::string& b) {
        return "edit " + q(x.maps) + " --melanin x1.1 --mask " + q(b) + T(x) + " -o " + q(x.f("e.exr"));
    });
    // Maps inputs: the kinds above, plus an image that is not a maps file.
    auto maps_kinds = binary_kinds("SKINSPACE_MAX_IMAGE_MB", table_file);
    maps_kinds.push_back({"plain_rgb_exr", [](const std::string& b, const std::string&) { write_face_exr(b); }, "", false, "params"});
    auto maps_good = [](const Ctx& x) { return slurp(x.maps); };
    add_input_cases(g, "reconstruct_maps", "exr", maps_kinds, maps_good, [=](const Ctx& x, const std::string& b) {
        return "reconstruct -q " + q(b) + T(x) + " -o " + q(x.f("a.exr"));
    });
    add_input_cases(g, "edit_maps", "exr", pick(maps_kinds, kBinaryPaths), maps_good, [=](const Ctx& x, const std::string& b) {
        return "edit --melanin x1.1 " + q(b) + T(x) + " -o " + q(x.f("e.exr"));
    });
    maps_kinds.pop_back();  // report: an RGB EXR passes the probe, then the figures need matplotlib
    add_input_cases(g, "report_maps", "exr", pick(maps_kinds, {"missing", "directory", "fifo_no_writer", "truncated_half", "other_type"}), maps_good, [=](const Ctx& x, const std::string& b) {
        return "report gamut -q --maps " + q(b) + T(x) + " -o " + q(x.f("r.html"));
    });
    // A byte inserted mid-file: OpenEXR reads the shifted data without an error (the chunk is
    // not checksummed); the maps checks count the pixels it makes invalid, and say so.
    accept(g, "reconstruct_maps/nul_bytes", "non-finite or out-of-range params", {"a.exr"});
    accept(g, "edit_maps/nul_bytes", "non-finite or out-of-range params", {"e.exr"});
    return g;
}

// Outputs: each command with its good inputs and a hostile -o.
Group outputs() {
    Group g{"Outputs", true, {}};
    struct Cmd {
        std::string name, input, out_name;  // input: a file in the case folder the command reads
        std::function<std::string(const Ctx&)> args;  // without -o
        bool runs_work;  // false: only the cases refused before any work are cheap (calibrate, report, merge)
        bool text_output;
    };
    const std::string fl = " --method flann -q";
    const std::vector<Cmd> cmds = {
        {"forward", "p.csv", "o.csv", [](const Ctx& x) { return "forward --table " + q(x.table) + " --params-csv " + q(x.f("p.csv")); }, true, true},
        // (CSV outputs go through the writer that forward's cases take: here only the refusals.)
        {"invert_rgb", "rgb.csv", "o.csv", [](const Ctx& x) { return "invert --method flann --table " + q(x.table) + " --rgb-csv " + q(x.f("rgb.csv")); }, false, true},
        {"invert_image", "face.exr", "m.exr", [fl](const Ctx& x) { return "invert" + fl + " --table " + q(x.table) + " " + q(x.f("face.exr")); }, true, false},
        {"reconstruct", "maps.exr", "a.exr", [](const Ctx& x) { return "reconstruct -q --table " + q(x.table) + " " + q(x.f("maps.exr")); }, true, false},
        {"edit", "maps.exr", "e.exr", [](const Ctx& x) { return "edit --melanin x1.1 --table " + q(x.table) + " " + q(x.f("maps.exr")); }, true, false},
        {"bake", "bake.toml", "o.h5", [](const Ctx& x) { return "bake --quiet --config " + q(x.f("bake.toml")); }, true, false},
        {"build_cache", "t.h5", "c.cache", [](const Ctx& x) { return "build-cache -q --resolution 4 --table " + q(x.f("t.h5")); }, true, false},
        {"train_mlp", "t.h5", "w.bin", [](const Ctx& x) {
             return "train-mlp -q --samples 64 --batch 16 --decoder-epochs 1 --encoder-epochs 1 --encoder-hidden 4 "
                    "--decoder-hidden 4 --table " + q(x.f("t.h5"));
         }, true, false},
        {"calibrate", "s.csv", "o.toml", [](const Ctx& x) { return "calibrate -q --walks 100 --spectra " + q(x.f("s.csv")); }, false, true},
        {"report", "s.csv", "r.html", [](const Ctx& x) { return "report gamut -q --spectra " + q(x.f("s.csv")) + " --table " + q(x.table); }, false, false},
        {"merge", "t.h5", "o.h5", [](const Ctx& x) { return "merge " + q(x.f("t.h5")); }, false, false},
    };
    for (const Cmd& c : cmds) {
        auto add = [&](const std::string& kind, std::function<std::string(const Ctx&)> out, int exit_code,
                       const std::string& needle, std::function<void(const Ctx&)> make = {},
                       std::vector<std::string> added = {}, bool root_only = false, bool non_root_only = false) {
            Case k;
            k.id = c.name + "/" + kind;
            auto args = c.args;
            const bool needs_copy = c.input == "t.h5" || c.input == "maps.exr";
            const std::string input = c.input;
            k.make = [make, needs_copy, input](const Ctx& x) {
                if (needs_copy) fs::copy_file(input == "t.h5" ? x.table : x.maps, x.f(input));
                if (make) make(x);
            };
            k.args = [args, out](const Ctx& x) { return args(x) + " -o " + out(x); };
            k.exit_code = exit_code;
            k.needle = needle;
            k.outputs = added;
            k.root_only = root_only;
            k.non_root_only = non_root_only;
            g.cases.push_back(std::move(k));
        };
        const std::string in = c.input, out = c.out_name;
        add("same_path_as_input", [in](const Ctx& x) { return q(x.f(in)); }, 1, "same file as input");
        add("hard_link_to_input", [](const Ctx& x) { return q(x.f("hard")); }, 1, "same file as input",
            [in](const Ctx& x) { fs::create_hard_link(x.f(in), x.f("hard")); });
        add("symlink_to_input", [](const Ctx& x) { return q(x.f("link")); }, 1, "same file as input",
            [in](const Ctx& x) { fs::create_symlink(in, x.f("link")); });
        add("dot_dot_path_to_input", [in](const Ctx& x) { return q(x.f("sub/../" + in)); }, 1, "same file as input",
            [](const Ctx& x) { fs::create_directory(x.f("sub")); });
        if (!c.runs_work) continue;
        add("missing_folder", [out](const Ctx& x) { return q(x.f("no/such/" + out)); }, 1, "no/such");
        // An existing folder: a file inside it for the commands that take batches (one name per
        // input), refused by the others.
        const std::string into = c.name == "invert_image"  ? "outdir/face_maps.exr"
                                 : c.name == "reconstruct" ? "outdir/maps_albedo.exr"
                                 : c.name == "edit"        ? "outdir/maps_edited.exr"
                                                           : "";
        add("a_directory", [](const Ctx& x) { return q(x.f("outdir")); }, into.empty() ? 1 : 0, into.empty() ? "outdir" : "",
            [](const Ctx& x) { fs::create_directory(x.f("outdir")); }, into.empty() ? std::vector<std::string>{} : std::vector<std::string>{into});
        add("dangling_link_into_missing_folder", [](const Ctx& x) { return q(x.f("dl")); }, 1, "",
            [](const Ctx& x) { fs::create_symlink("no/such/file", x.f("dl")); });
        add("full_device", [](const Ctx& x) { return q(x.f("full")); }, 1,
            c.name == "bake" ? "not a device" : "No space left on device",
            [](const Ctx& x) { ASSERT_TRUE(make_node(x.f("full"), 1, 7)); }, {}, true);
        add("read_only_folder", [out](const Ctx& x) { return q(x.f("ro/" + out)); }, 1, "ro/",
            [](const Ctx& x) {
                fs::create_directory(x.f("ro"));
                fs::permissions(x.f("ro"), fs::perms::owner_read | fs::perms::owner_exec);
            }, {}, false, true);
        // Accepted: a symlink to another file keeps its link and gets its target replaced.
        add("symlink_to_other_file", [](const Ctx& x) { return q(x.f("lnk")); }, 0, "",
            [](const Ctx& x) {
                write(x.f("target"), "old\n");
                fs::create_symlink("target", x.f("lnk"));
            }, {"target"});
        if (c.text_output)
            add("null_device", [](const Ctx& x) { return q(x.f("null")); }, 0, "",
                [](const Ctx& x) { ASSERT_TRUE(make_node(x.f("null"), 1, 3)); }, {}, true);
    }
    return g;
}

// Bad option values and combinations: exit 2 with the option named, before any file is read
// (each case's inputs exist and are good, so a late check would show as another error).
Group options(const std::string& name, const std::vector<std::tuple<std::string, std::string, std::string>>& rows) {
    Group g{name, false, {}};
    for (const auto& [base, extra, needle] : rows) {
        Case c;
        c.id = base.substr(0, base.find(" {D}")) + " " + extra;
        const std::string b = base, e = extra;
        c.args = [b, e](const Ctx& x) {
            std::string s = b + " " + e;
            for (size_t at = s.find("{D}"); at != std::string::npos; at = s.find("{D}")) s.replace(at, 3, x.dir);
            return s;
        };
        c.exit_code = 2;
        c.needle = needle;
        g.cases.push_back(std::move(c));
    }
    return g;
}

// Base commands with good inputs; {D} is the case folder.
const std::string kFwd = "forward --table {D}/never_loaded.h5 --params-csv {D}/p.csv -o {D}/o.csv";
const std::string kInvCsv = "invert --rgb-csv {D}/rgb.csv --table {D}/never_loaded.h5 -o {D}/o.csv";
const std::string kInvImg = "invert {D}/face.exr --table {D}/never_loaded.h5 -o {D}/m.exr";
const std::string kRec = "reconstruct {D}/face.exr --table {D}/never_loaded.h5 -o {D}/a.exr";
const std::string kEdit = "edit {D}/face.exr --table {D}/never_loaded.h5 -o {D}/e.exr";
const std::string kSim = "simulate --melanin 0.05 --eumelanin-ratio 0.7 --blood 0.02 --oxygenation 0.75 --thickness-um 100 --wavelengths 500 --walks 100";
const std::string kAbs = "absorption --melanin 0.05 --eumelanin-ratio 0.7 --blood 0.02 --oxygenation 0.75 --wavelengths 500";

std::vector<std::tuple<std::string, std::string, std::string>> invert_option_rows() {
    std::vector<std::tuple<std::string, std::string, std::string>> r;
    // Every row on the CSV form; the image form (its own colour-space checks, the same option
    // checks before them) gets every row whose value is checked by a different rule.
    for (const std::string& base : {kInvCsv, kInvImg}) {
        if (base == kInvImg) {
            for (const char* row : {"--method nope", "--exposure=-0.5", "--exposure=nan", "--colorspace NotASpace",
                                    "--output-colorspace NotASpace", "--zip-level=0", "--strip-rows=0", "--layout bogus",
                                    "--compression lzma", "--unoccluded-prior=nan", "--mlp {D}/p.csv", "--refine bogus"})
                r.emplace_back(base, row, std::string(row).find("colorspace") != std::string::npos ? "colour space" : "");
            continue;
        }
        for (const char* v : {"nope", "CACHE", ""}) r.emplace_back(base, std::string("--method '") + v + "'", "");
        for (const char* v : {"bogus", "sometimes"}) r.emplace_back(base, std::string("--refine ") + v, "--refine");
        for (const char* v : {"-0.5", "0", "nan", "inf", "abc", "1e999", "auto2", "-inf"})
            r.emplace_back(base, std::string("--exposure=") + v, "--exposure");
        for (const char* v : {"NotASpace", "srgb texture", "Linear Rec.907"}) r.emplace_back(base, std::string("--colorspace '") + v + "'", "colour space");
        r.emplace_back(base, "--mlp {D}/p.csv", "--mlp");
        r.emplace_back(base, "--mlp {D}/p.csv --method flann", "--mlp");
        r.emplace_back(base, "--refine never --method flann", "--refine");
        r.emplace_back(base, "--unoccluded-prior 0.3 --method mlp", "--unoccluded-prior");
        for (const char* v : {"1", "-0.1", "nan", "abc", "inf"}) r.emplace_back(base, std::string("--unoccluded-prior=") + v, "unoccluded");
        for (const char* v : {"0", "10", "abc", "-1", "nan"}) r.emplace_back(base, std::string("--zip-level=") + v, "zip-level");
        for (const char* v : {"0", "-1", "abc", "1048577", "1e3", "nan"}) r.emplace_back(base, std::string("--strip-rows=") + v, "strip-rows");
        for (const char* v : {"bogus", "single"}) r.emplace_back(base, std::string("--layout ") + v, "layout");
        for (const char* v : {"lzma", "dwaa", "b44"}) r.emplace_back(base, std::string("--compression ") + v, "compression");
        r.emplace_back(base, "--output-colorspace NotASpace", base == kInvCsv ? "apply to an input image only" : "colour space");
        r.emplace_back(base, "--bogus-flag", "--bogus-flag");
        r.emplace_back(base, "--colrspace ACEScg", "did you mean '--colorspace'");
    }
    for (const char* opt : {"--mask {D}/face.exr", "--layer albedo", "--previews {D}/prev", "--ocio-config aces-cg", "--layout per-map"})
        r.emplace_back(kInvCsv, opt, "apply to an input image only");
    r.emplace_back("invert -o {D}/o.csv", "", "give an input image or --rgb-csv");
    r.emplace_back(kInvImg, "--rgb-csv {D}/rgb.csv", "not both");
    r.emplace_back("invert {D}/face.exr", "", "-o");
    return r;
}

std::vector<std::tuple<std::string, std::string, std::string>> maps_option_rows() {
    std::vector<std::tuple<std::string, std::string, std::string>> r;
    for (const char* v : {"bogus", "KEEP", ""}) r.emplace_back(kRec, std::string("--occlusion '") + v + "'", "--occlusion");
    for (const char* v : {"abc", "900:800:10", "700:1000:0", "700:1000:-50", "nan", "850,,abc", "inf"})
        r.emplace_back(kRec, std::string("--bands '") + v + "'", "--bands");
    for (const char* v : {"Q", "A,Z", "d66", "A,FL2,LED-B9"}) r.emplace_back(kRec, std::string("--illuminant ") + v, "--illuminant");
    for (const char* v : {"lzma", "dwab"}) r.emplace_back(kRec, std::string("--compression ") + v, "compression");
    r.emplace_back(kRec, "--colorspace NotASpace", "colour space");
    r.emplace_back(kRec, "--output-colorspace NotASpace", "colour space");
    r.emplace_back(kRec, "--bogus", "--bogus");
    r.emplace_back("reconstruct -o {D}/a.exr", "", "maps");
    for (const char* v : {"y2", "x", "+", "=abc", "x1.3x", "/2", "xnan", "+inf", "=1e999", "x-2"})
        r.emplace_back(kEdit, std::string("--melanin '") + v + "'", "--melanin");
    for (const char* opt : {"--blood", "--oxygenation", "--thickness-um", "--occlusion", "--eumelanin-ratio"})
        r.emplace_back(kEdit, std::string(opt) + " abc", opt);
    for (const char* v : {"bogus", "TAN", ""}) r.emplace_back(kEdit, std::string("--preset '") + v + "'", "preset");
    r.emplace_back(kEdit, "", "no edit given");
    for (const char* v : {"-1", "nan", "1e9", "abc", "inf"}) r.emplace_back(kEdit, std::string("--melanin x1.1 --mask {D}/face.exr --feather=") + v, "feather");
    r.emplace_back(kEdit, "--melanin x1.1 --feather 5", "--feather needs --mask");
    for (const char* v : {"lzma", "b44a"}) r.emplace_back(kEdit, std::string("--melanin x1.1 --compression ") + v, "compression");
    r.emplace_back(kEdit, "--melanim x1.2", "did you mean '--melanin'");
    r.emplace_back("edit {D}/face.exr --melanin x1.1", "", "-o");
    return r;
}

std::vector<std::tuple<std::string, std::string, std::string>> other_option_rows() {
    std::vector<std::tuple<std::string, std::string, std::string>> r;
    // forward, color
    for (const char* v : {"nope", "TABLE", ""}) r.emplace_back(kFwd, std::string("--method '") + v + "'", "--method");
    r.emplace_back(kFwd, "--mlp {D}/p.csv", "--mlp");
    r.emplace_back(kFwd, "--spectrum=maybe", "spectrum");
    r.emplace_back("forward -o {D}/o.csv", "", "params-csv");
    r.emplace_back("color {D}/s.csv", "--illuminant D66", "did you mean 'D65'");
    r.emplace_back("color {D}/s.csv", "--illuminant ''", "--illuminant");
    r.emplace_back("color {D}/s.csv", "--illuminant LED-B9", "--illuminant");
    for (const char* v : {"5", "abc", "2.0", ""}) r.emplace_back("color {D}/s.csv", std::string("--observer '") + v + "'", "observer");
    r.emplace_back("color {D}/s.csv {D}/s.csv", "", "");
    r.emplace_back("color", "", "spectra");
    // simulate, absorption
    for (const char* v : {"-1", "5", "99", "abc", "1e3x", "1099511627777"}) r.emplace_back(kSim, std::string("--walks=") + v, "walks");
    for (const char* v : {"x", "WHITE"}) r.emplace_back(kSim, std::string("--estimator ") + v, "estimator");
    for (const char* v : {"x", "mirror"}) r.emplace_back(kSim, std::string("--boundary ") + v, "--boundary");
    for (const std::string& base : {kSim, kAbs}) {
        for (const char* v : {"5", "-1", "nan", "0", "abc", "inf"}) r.emplace_back(base, std::string("--melanin=") + v, "melanin");
        for (const char* v : {"2", "nan"}) r.emplace_back(base, std::string("--blood=") + v, "blood");
        for (const char* v : {"abc", "1000:380:2", "5000", "380:1000:0", "nan", "380:1000:-2", "100"})
            r.emplace_back(base, std::string("--wavelengths=") + v, "wavelength");
        r.emplace_back(base, "--oxygenation -0.5", "oxygenation");
    }
    const std::string sim_no_thickness = kSim.substr(0, kSim.find(" --thickness-um")) + kSim.substr(kSim.find(" --wavelengths"));
    for (const char* v : {"0", "5000", "nan"}) r.emplace_back(sim_no_thickness, std::string("--thickness-um=") + v, "thickness_um");
    r.emplace_back("simulate --melanin 0.05", "", "required");
    r.emplace_back("absorption --melanin 0.05", "", "required");
    // bake, merge
    for (const char* v : {"x", "4/2", "-1/2", "0/0", "1/2/3", "2/2", "a/b", "0/-3"})
        r.emplace_back("bake --quiet --config {D}/bake.toml -o {D}/o.h5", std::string("--shard ") + v, "--shard");
    r.emplace_back("bake --quiet --config {D}/bake.toml", "", "output");
    r.emplace_back("merge -o {D}/o.h5", "", "shards");
    // build-cache, train-mlp
    const std::string bc = "build-cache --table {D}/never_loaded.h5 -o {D}/c.cache";
    for (const char* v : {"2", "513", "abc", "-1", "nan"}) r.emplace_back(bc, std::string("--resolution=") + v, "resolution");
    for (const char* v : {"0", "2", "nan", "-1", "inf"}) r.emplace_back(bc, std::string("--min-occlusion=") + v, "min-occlusion");
    const std::string tm = "train-mlp -q --table {D}/never_loaded.h5 -o {D}/w.bin";
    const std::pair<const char*, const char*> mlp_bad[] = {
        {"--samples 1", "samples"}, {"--samples -5", "samples"}, {"--samples abc", "samples"}, {"--batch 0", "batch"},
        {"--batch 100000000", "batch"}, {"--learning-rate 0", "learning_rate"}, {"--learning-rate nan", "learning_rate"},
        {"--learning-rate 2", "learning_rate"}, {"--typical-fraction 2", "typical_fraction"},
        {"--typical-fraction nan", "typical_fraction"}, {"--min-occlusion 0", "min_occlusion"},
        {"--min-occlusion nan", "min_occlusion"}, {"--encoder-hidden 0", "hidden"}, {"--encoder-hidden 2000", "hidden"},
        {"--decoder-hidden -3", "hidden"}, {"--w-cycle -1", "loss weights"}, {"--w-param nan", "loss weights"},
        {"--smooth-step 0", "smooth_step"}, {"--decoder-epochs -1", "epochs"}, {"--seed abc", "seed"},
        {"--color-weight nan", "color"}};
    for (const auto& [opt, needle] : mlp_bad) r.emplace_back(tm, opt, needle);
    // calibrate, report, info, demo, global
    const std::string cal = "calibrate -q --spectra {D}/s.csv -o {D}/o.toml";
    for (const char* v : {"--walks 5", "--walks 200000000", "--walks abc", "--folds 1", "--folds -2", "--bootstrap -1",
                          "--min-bands 0", "--min-bands abc"})
        r.emplace_back(cal, v, std::string(v).substr(2, std::string(v).find(' ') - 2));
    r.emplace_back("calibrate -o {D}/o.toml", "", "spectra");
    r.emplace_back("report bogus -o {D}/r.html", "", "kind");
    r.emplace_back("report similarity -o {D}/r.html --table {D}/never_loaded.h5", "", "needs measured spectra");
    r.emplace_back("report gamut", "", "output");
    r.emplace_back("info {D}/a.h5 {D}/b.h5", "", "");
    r.emplace_back("info --json=maybe", "", "json");
    for (const char* v : {"--method nope", "--size 4", "--size abc", "--size 20000"})
        r.emplace_back("demo -q -o {D}/demo --table {D}/never_loaded.h5", v, std::string(v).substr(2, std::string(v).find(' ') - 2));
    for (const char* v : {"", "invrt", "--bogus", "help nope", "recontruct x -o y", "color --illuminant"})
        r.emplace_back(v, "", "");
    return r;
}

std::vector<Group> all_groups(const std::string& face_exr, const std::string& table_file) {
    std::vector<Group> g;
    g.push_back(text_inputs());
    g.push_back(table_inputs(face_exr));
    g.push_back(image_inputs(table_file));
    g.push_back(outputs());
    g.push_back(options("InvertOptions", invert_option_rows()));
    g.push_back(options("MapsOptions", maps_option_rows()));
    g.push_back(options("OtherOptions", other_option_rows()));
    return g;
}

// ---------------------------------------------------------------------------------------------
// Running a case.

struct RunResult {
    int exit_code = -1;
    long peak_rss_kb = 0;
    bool hung = false;
    std::string out, err;
};

RunResult run_guarded(const std::string& args, const std::string& env, const std::string& scratch) {
    const std::string out = scratch + "/cli.out", err = scratch + "/cli.err";
    const std::string cmd = env + " exec '" + testing::cli_path() + "' " + args + " < /dev/null > '" + out + "' 2> '" + err + "'";
    RunResult r;
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::setpgid(0, 0);
        ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    int status = 0;
    struct rusage ru {};
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
        const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
        if (w == pid) break;
        if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(kHangGuardSeconds)) {
            ::kill(-pid, SIGKILL);
            ::kill(pid, SIGKILL);
            ::wait4(pid, &status, 0, &ru);
            r.hung = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.peak_rss_kb = ru.ru_maxrss;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
}

size_t count_lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

class HostileMatrix : public ::testing::TestWithParam<std::string> {
protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<testing::TempDir>();
        s_root = ::geteuid() == 0;
        s_baseline_kb = run_guarded("--help", "", s_dir->path().string()).peak_rss_kb;
        // Files of other types (the "other_type" kind) and the images that kinds truncate.
        write_face_exr(s_dir->file("face.exr"));
        write_8bit(s_dir->file("face.png"), 16, 12);
        write_8bit(s_dir->file("face.jpg"), 64, 48);
        write(s_dir->file("not_a_table.h5"), "\x89HDF\r\n\x1a\n" + std::string(600, 'x'));
    }
    static void TearDownTestSuite() { s_dir.reset(); }

    // The tiny table, its maps and MLP weights, made once for this process.
    static void bake() {
        if (!s_table.empty()) return;
        s_table = s_dir->file("t.h5");
        const std::string cfg = s_dir->file("bake.toml");
        write(cfg, bake_config());
        auto r = testing::run_cli("bake --quiet --config " + q(cfg) + " -o " + q(s_table), s_dir->path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        r = testing::run_cli("invert -q --method flann " + q(s_dir->file("face.exr")) + " --table " + q(s_table) + " -o " +
                                 q(s_dir->file("maps.exr")),
                             s_dir->path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        r = testing::run_cli("train-mlp -q --samples 64 --batch 16 --decoder-epochs 1 --encoder-epochs 1 --encoder-hidden 4 "
                             "--decoder-hidden 4 --table " + q(s_table) + " -o " + q(s_dir->file("w.bin")),
                             s_dir->path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        s_maps = s_dir->file("maps.exr");
        fs::remove(s_dir->file("cli.out"));  // run_cli's captures
        fs::remove(s_dir->file("cli.err"));
    }

    // The suite folder's own files (table, maps, weights, images): every case folder is
    // removed after its case, so this is what no case may change.
    static std::map<std::string, std::string> snapshot_of_shared() { return testing::snapshot(s_dir->path().string()); }

    static std::unique_ptr<testing::TempDir> s_dir;
    static std::string s_table, s_maps;
    static long s_baseline_kb;
    static bool s_root;
};
std::unique_ptr<testing::TempDir> HostileMatrix::s_dir;
std::string HostileMatrix::s_table, HostileMatrix::s_maps;
long HostileMatrix::s_baseline_kb = 0;
bool HostileMatrix::s_root = false;

const std::vector<std::string> kGroupNames = {"TextInputs",    "TableInputs", "ImageInputs", "Outputs",
                                              "InvertOptions", "MapsOptions", "OtherOptions"};

TEST_P(HostileMatrix, Cases) {
    std::vector<Group> groups = all_groups(s_dir->file("face.exr"), s_dir->file("not_a_table.h5"));
    const auto it = std::find_if(groups.begin(), groups.end(), [](const Group& g) { return g.name == GetParam(); });
    ASSERT_NE(it, groups.end());
    const Group& g = *it;
    if (g.needs_table) {
        bake();
        ASSERT_FALSE(s_table.empty());
    }
    const auto shared_before = snapshot_of_shared();
    size_t ran = 0, skipped = 0;
    long worst_rss = 0;
    std::string worst_case;
    for (size_t i = 0; i < g.cases.size(); ++i) {
        const Case& c = g.cases[i];
        // Debugging: $SKINSPACE_MATRIX_ONLY runs the cases whose id contains it.
        if (const char* only = std::getenv("SKINSPACE_MATRIX_ONLY"); only && c.id.find(only) == std::string::npos) continue;
        if ((c.root_only && !s_root) || (c.non_root_only && s_root)) {
            ++skipped;
            continue;
        }
        const std::string dir = s_dir->file(g.name + "_" + std::to_string(i));
        fs::create_directory(dir);
        const Ctx x{dir, s_table, s_maps};
        populate(x);
        if (c.make) c.make(x);
        if (::testing::Test::HasFatalFailure()) return;
        const auto before = testing::snapshot(dir);
        const std::string args = c.args(x);
        const std::string what = g.name + " " + c.id + ": skinspace " + args;
        const auto t0 = std::chrono::steady_clock::now();
        const RunResult r = run_guarded(args, c.env, s_dir->path().string());
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        ++ran;
        if (std::getenv("SKINSPACE_MATRIX_VERBOSE"))  // debugging: one line per case
            std::printf("[ case     ] %s %s: exit %d, %ld KB, %.0f ms, %zu stderr lines: %s\n", g.name.c_str(), c.id.c_str(),
                        r.exit_code, r.peak_rss_kb, ms, count_lines(r.err), r.err.substr(0, 300).c_str());
        ASSERT_FALSE(r.hung) << what << ": still running after " << kHangGuardSeconds << " s";
        EXPECT_EQ(r.exit_code, c.exit_code) << what << "\n" << r.err;
        if (c.exit_code != 0) {
            EXPECT_EQ(r.err.rfind("skinspace: error: ", 0), 0u) << what << "\n" << r.err;
            EXPECT_EQ(count_lines(r.err), 1u) << what << ": not one line:\n" << r.err;
            // A message of our own, not a library's raw exception text.
            for (const char* raw : {"filesystem error", "std::", "basic_string", "stoi", "stod"})
                EXPECT_EQ(r.err.find(raw), std::string::npos) << what << ": raw '" << raw << "' in: " << r.err;
            EXPECT_NE(r.err.find(c.needle), std::string::npos) << what << ": expected '" << c.needle << "' in: " << r.err;
            if (!c.stdout_ok) {
                EXPECT_TRUE(r.out.empty()) << what << ": stdout on error: " << r.out.substr(0, 200);
            }
        } else {
            EXPECT_EQ(r.err.find("skinspace: error"), std::string::npos) << what << "\n" << r.err;
            if (!c.needle.empty()) {
                EXPECT_NE(r.err.find("skinspace: warning: "), std::string::npos) << what << "\n" << r.err;
            }
            EXPECT_NE(r.err.find(c.needle), std::string::npos) << what << "\n" << r.err;
        }
        auto after = testing::snapshot(dir);
        auto expected = before;
        for (const std::string& name : c.outputs) {
            after.erase(name);
            expected.erase(name);
        }
        EXPECT_EQ(after, expected) << what << ": inputs changed, or a file / temporary was left";
        // Every case fails (or succeeds) before its large work: well within a bound over the
        // CLI's own start-up footprint.
        EXPECT_LT(r.peak_rss_kb, s_baseline_kb + kRssOverStartKb) << what;
#if !defined(__SANITIZE_ADDRESS__)
        EXPECT_LT(r.peak_rss_kb, kRssAbsoluteKb) << what;
#endif
        if (r.peak_rss_kb > worst_rss) {
            worst_rss = r.peak_rss_kb;
            worst_case = c.id;
        }
        std::error_code ec;
        fs::permissions(dir, fs::perms::all, ec);
        for (const auto& e : fs::recursive_directory_iterator(dir, ec))
            if (e.is_directory(ec)) fs::permissions(e.path(), fs::perms::all, ec);
        fs::remove_all(dir, ec);
    }
    const auto shared_after = snapshot_of_shared();
    std::string changed;
    for (const auto& [name, bytes] : shared_after)
        if (!shared_before.count(name) || shared_before.at(name) != bytes) changed += " " + name;
    for (const auto& [name, bytes] : shared_before)
        if (!shared_after.count(name)) changed += " -" + name;
    EXPECT_TRUE(changed.empty()) << "the suite folder's table, maps or images changed:" << changed;
    std::printf("[ matrix   ] %s: %zu cases run, %zu skipped (root: %s); peak RSS %ld KB at most (%s), start-up %ld KB\n",
                g.name.c_str(), ran, skipped, s_root ? "yes" : "no", worst_rss, worst_case.c_str(), s_baseline_kb);
}

INSTANTIATE_TEST_SUITE_P(Group, HostileMatrix, ::testing::ValuesIn(kGroupNames),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// The whole matrix holds at least issue 17's ~470 cases.
TEST(HostileMatrixSize, AtLeast470Cases) {
    testing::TempDir d;
    size_t total = 0;
    std::string per_group;
    for (const Group& g : all_groups(d.file("face.exr"), d.file("t.h5"))) {
        total += g.cases.size();
        per_group += " " + g.name + " " + std::to_string(g.cases.size());
    }
    std::printf("[ matrix   ] %zu cases:%s\n", total, per_group.c_str());
    EXPECT_GE(total, 470u);
    EXPECT_EQ(all_groups(d.file("face.exr"), d.file("t.h5")).size(), kGroupNames.size());
}

}  // namespace
}  // namespace skinspace
