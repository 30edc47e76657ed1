#include "table/table_info.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/checksum.h"
#include "core/paths.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

std::string json_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '"': o += "\\\""; break;
            case '\\': o += "\\\\"; break;
            case '\n': o += "\\n"; break;
            case '\t': o += "\\t"; break;
            default:
                if (static_cast<unsigned char>(c) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    o += buf;
                } else {
                    o += c;
                }
        }
    }
    return o;
}

}  // namespace

TableInfo inspect_table(const std::string& path) {
    TableInfo info;
    info.path = path;
    std::error_code ec;
    info.file_bytes = std::filesystem::file_size(path, ec);
    if (ec) info.file_bytes = 0;  // file_size returns uintmax_t(-1) on error
    try {
        // Every dataset read and verified; the standard errors counted per 8-bit code instead of
        // decoded (lut/default.h5: 557 MB and 2.5 s before). decode_stderr increases with the
        // code, so the value of rank n / 2 and the largest follow from the counts exactly as
        // from the decoded values.
        std::array<uint64_t, 256> counts{};
        TableReadOptions all;
        all.load_stderr = false;
        all.stderr_code_counts = &counts;
        info.table = read_table(path, all);
        info.intact = true;
        uint64_t total = 0;
        for (uint64_t c : counts) total += c;
        if (total > 0) {
            const uint64_t rank = total / 2;  // 0-based, as nth_element at size / 2
            uint64_t below = 0;
            int code = 0;
            while (below + counts[size_t(code)] <= rank) below += counts[size_t(code++)];
            info.stderr_median = decode_stderr(uint8_t(code));
            int top = 255;
            while (counts[size_t(top)] == 0) --top;
            info.stderr_max = decode_stderr(uint8_t(top));
        }
    } catch (const std::exception& e) {
        info.problem = e.what();
    }
    return info;
}

ModelIdentity identify_model(const std::string& model_toml) {
    ModelIdentity m;
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)fnv1a64(model_toml.data(), model_toml.size()));
    m.digest_hex = hex;
    struct Shipped {
        const char* file;
        const char* name;
        const char* what;
    };
    static const Shipped kShipped[] = {
        {"model.toml", "paper", "the paper's model (Aliaga et al. 2023)"},
        {"model_calibrated.toml", "calibrated", "the calibrated model (fitted to NIST half A; config/CALIBRATION.md)"},
    };
    for (const Shipped& s : kShipped) {
        std::ifstream in(config_dir() + "/" + s.file, std::ios::binary);
        if (!in) continue;
        std::ostringstream text;
        text << in.rdbuf();
        if (text.str() != model_toml) continue;
        m.name = s.name;
        m.description = std::string(s.what) + ", config/" + s.file;
        return m;
    }
    m.name = "custom";
    m.description = model_toml.empty() ? "unknown (the table stores no model text)"
                                        : "custom (no shipped config has this text; `info --json` prints it as model_toml)";
    return m;
}

std::string table_info_text(const TableInfo& i) {
    std::ostringstream o;
    o << "table: " << i.path << " (" << i.file_bytes << " bytes)\n";
    if (!i.intact) {
        o << "checksums: FAILED: " << i.problem << "\n";
        return o.str();
    }
    const SkinTable& t = i.table;
    o << "checksums: ok (every dataset and the attributes)\n";
    o << "nodes: " << t.nodes() << "\n";
    for (const Axis& a : t.grid.axes)
        o << "  " << a.name << ": " << a.nodes << " nodes, " << a.min << " - " << a.max << ", uniform in "
          << warp_name(a.warp) << "\n";
    o << "wavelengths: " << t.wavelengths() << " (" << t.wavelengths_nm.front() << " - " << t.wavelengths_nm.back()
      << " nm)\n";
    o << "spectra: " << (t.pca_components ? std::to_string(t.pca_components) + " principal components of ln R" : "full, float32");
    if (t.pca_components)
        o << " (reconstruction error RMS " << t.provenance.pca_rms_error << ", max " << t.provenance.pca_max_abs_error << ")";
    o << "\n";
    o << "standard error of R: median " << i.stderr_median << ", max " << i.stderr_max << "\n";
    const TableProvenance& p = t.provenance;
    const ModelIdentity model = identify_model(p.model_toml);
    o << "model: " << model.description << " (text digest " << model.digest_hex << ")\n";
    o << "walks per wavelength: " << p.walks_per_wavelength << "\nseed: " << p.seed << "\nexit boundary: " << p.boundary
      << "\ncode version: " << p.code_version << "\ncreated: " << p.created_utc << "\nMonte Carlo wall time: "
      << p.wall_time_s << " s\nbias: " << p.bias_bound << "\n";
    return o.str();
}

std::string table_info_json(const TableInfo& i) {
    std::ostringstream o;
    o.precision(10);
    o << "{\n  \"path\": \"" << json_escape(i.path) << "\",\n  \"file_bytes\": " << i.file_bytes
      << ",\n  \"intact\": " << (i.intact ? "true" : "false") << ",\n  \"problem\": \"" << json_escape(i.problem) << "\"";
    if (i.intact) {
        const SkinTable& t = i.table;
        const TableProvenance& p = t.provenance;
        const ModelIdentity model = identify_model(p.model_toml);
        o << ",\n  \"model\": {\"name\": \"" << model.name << "\", \"description\": \"" << json_escape(model.description)
          << "\", \"digest\": \"" << model.digest_hex << "\"}";
        o << ",\n  \"nodes\": " << t.nodes() << ",\n  \"axes\": [";
        for (size_t k = 0; k < t.grid.axes.size(); ++k) {
            const Axis& a = t.grid.axes[k];
            o << (k ? ", " : "") << "{\"name\": \"" << a.name << "\", \"nodes\": " << a.nodes << ", \"min\": " << a.min
              << ", \"max\": " << a.max << ", \"warp\": \"" << warp_name(a.warp) << "\"}";
        }
        o << "],\n  \"wavelengths_nm\": {\"count\": " << t.wavelengths() << ", \"first\": " << t.wavelengths_nm.front()
          << ", \"last\": " << t.wavelengths_nm.back() << "},\n  \"pca_components\": " << t.pca_components
          << ",\n  \"stderr_median\": " << i.stderr_median << ",\n  \"stderr_max\": " << i.stderr_max
          << ",\n  \"walks_per_wavelength\": " << p.walks_per_wavelength << ",\n  \"seed\": " << p.seed
          << ",\n  \"boundary\": \"" << p.boundary << "\",\n  \"code_version\": \"" << json_escape(p.code_version)
          << "\",\n  \"created_utc\": \"" << p.created_utc << "\",\n  \"wall_time_s\": " << p.wall_time_s
          << ",\n  \"walks_capped\": " << p.walks_capped << ",\n  \"bias_bound\": \"" << json_escape(p.bias_bound)
          << "\",\n  \"model_toml\": \"" << json_escape(p.model_toml) << "\",\n  \"bake_toml\": \""
          << json_escape(p.bake_toml) << "\"";
    }
    o << "\n}\n";
    return o.str();
}

}  // namespace skinspace
