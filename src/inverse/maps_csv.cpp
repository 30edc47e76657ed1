#include "inverse/maps_csv.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "color/cielab.h"
#include "core/paths.h"
#include "table/table_io.h"

namespace skinspace {

namespace {

const char* const kForwardColumns[] = {"X", "Y", "Z", "L", "a", "b", "r_lin", "g_lin", "b_lin", "clamped"};
const char* const kOcclusion = "occlusion";

void append_number(std::string& s, double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    s += buf;
}

// 1-based field index of a named column, for "FILE:LINE:COL" messages.
size_t field_of(const CsvTable& t, const std::string& name) {
    for (size_t j = 0; j < t.names.size(); ++j)
        if (t.names[j] == name) return j + 1;
    return 0;
}

std::string where(const CsvTable& t, size_t row, const std::string& name) {
    return t.path + ":" + std::to_string(t.line_of_row[row]) + ":" + std::to_string(field_of(t, name));
}

}  // namespace

const std::vector<double>& csv_column(const CsvTable& t, const std::string& name) {
    if (!t.names.empty() && t.names[0] == name) return t.x;
    for (size_t j = 1; j < t.names.size(); ++j)
        if (t.names[j] == name) return t.columns[j - 1];
    std::string have;
    for (size_t j = 0; j < t.names.size(); ++j) have += (j ? ", " : "") + t.names[j];
    throw std::runtime_error(t.path + ": no column named '" + name + "' (columns: " + have + ")");
}

namespace {

std::shared_ptr<const SkinTable> load_table_for_maps(const std::string& path, const TableReadOptions& what) {
    const std::string p = path.empty() ? default_table_path() : path;
    // Nothing at all at the path (a dangling link or a link loop is something: the reader's own
    // check names what is wrong with it, instead of a raw filesystem_error).
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(p, ec)))
        throw std::runtime_error("table '" + p + "' does not exist" +
                                 (path.empty() ? std::string(" (the default table)") : std::string()) +
                                 "; bake one with `skinspace bake --config " + config_dir() + "/default.toml -o " + p +
                                 "` (or a smaller config for a quick test table), or pass --table FILE");
    return std::make_shared<const SkinTable>(read_table(p, what));
}

}  // namespace

std::shared_ptr<const SkinTable> load_map_table(const std::string& path) {
    return load_table_for_maps(path, TableReadOptions{false});
}

std::shared_ptr<const SkinTable> load_colour_table(const std::string& path) {
    TableReadOptions what;
    what.load_stderr = false;
    what.load_spectra = false;
    return load_table_for_maps(path, what);
}

ParamsCsv read_params_csv(const std::string& path) {
    ParamsCsv in;
    in.table = read_csv_table(path, CsvReadOptions{false, false});
    // An input column named like an output column (the `b` of `invert --rgb-csv`'s r,g,b against
    // CIELAB b) is echoed as input_<name>, so that invert's output is a valid input as it is.
    for (std::string& name : in.table.names)
        for (const char* c : kForwardColumns)
            if (name == c) {
                std::string renamed = "input_" + name;
                while (std::find(in.table.names.begin(), in.table.names.end(), renamed) != in.table.names.end())
                    renamed = "input_" + renamed;
                name = renamed;
                break;
            }
    const CsvTable& t = in.table;
    std::array<const std::vector<double>*, kParamCount> col{};
    for (int d = 0; d < kParamCount; ++d) col[d] = &csv_column(t, kParamNames[d]);
    in.has_occlusion = field_of(t, kOcclusion) != 0;
    const size_t n = t.x.size();
    in.params.resize(n);
    in.occlusion.assign(n, 1.0);
    for (size_t i = 0; i < n; ++i) {
        std::array<double, kParamCount> a;
        for (int d = 0; d < kParamCount; ++d) a[d] = (*col[d])[i];
        in.params[i] = array_to_params(a);
    }
    if (in.has_occlusion) {
        const std::vector<double>& o = csv_column(t, kOcclusion);
        for (size_t i = 0; i < n; ++i) {
            // o scales the albedo (rgb = o * albedo): a fraction of the light, so [0, 1].
            if (!(o[i] >= 0 && o[i] <= 1)) {
                char v[32];
                std::snprintf(v, sizeof v, "%.9g", o[i]);
                throw std::runtime_error(where(t, i, kOcclusion) + ": occlusion = " + v +
                                         " is outside [0, 1] (rgb = occlusion * albedo)");
            }
            in.occlusion[i] = o[i];
        }
    }
    return in;
}

std::string forward_csv(const ForwardMap& forward, const ParamsCsv& in, bool spectra) {
    const size_t n = in.params.size(), w = forward.table().wavelengths();
    std::vector<ForwardColor> colors(n);
    forward.colors(in.params.data(), n, colors.data());
    std::vector<float> refl;
    if (spectra) {
        refl.resize(n * w);
        forward.spectra(in.params.data(), n, refl.data());
    }
    return forward_csv(in, colors, forward.table().wavelengths_nm, spectra ? &refl : nullptr, forward.white_xyz());
}

std::string forward_csv(const ParamsCsv& in, const std::vector<ForwardColor>& colors, const std::vector<double>& wavelengths_nm,
                        const std::vector<float>* spectra_in, const Eigen::Vector3d& white_xyz) {
    const CsvTable& t = in.table;
    const size_t n = in.params.size(), w = wavelengths_nm.size();
    const bool spectra = spectra_in != nullptr;
    static const std::vector<float> none;
    const std::vector<float>& refl = spectra ? *spectra_in : none;

    std::string s;
    for (size_t j = 0; j < t.names.size(); ++j) s += (j ? "," : "") + t.names[j];
    for (const char* c : kForwardColumns) s += std::string(",") + c;
    if (spectra)
        for (double nm : wavelengths_nm) {
            char buf[48];
            std::snprintf(buf, sizeof buf, ",R_%g", nm);
            s += buf;
        }
    s += '\n';
    for (size_t i = 0; i < n; ++i) {
        append_number(s, t.x[i]);
        for (const auto& c : t.columns) {
            s += ',';
            append_number(s, c[i]);
        }
        const double o = in.occlusion[i];
        const Eigen::Vector3d xyz = o * colors[i].xyz, rgb = o * colors[i].rgb_linear;
        // L*a*b* of the occluded colour (for o = 1 the map's own Lab).
        const Eigen::Vector3d lab = o == 1.0 ? colors[i].lab : xyz_to_lab(xyz, white_xyz);
        for (const Eigen::Vector3d* v : {&xyz, &lab, &rgb})
            for (int k = 0; k < 3; ++k) {
                s += ',';
                append_number(s, (*v)[k]);
            }
        s += colors[i].clamped ? ",1" : ",0";
        for (size_t k = 0; spectra && k < w; ++k) {
            s += ',';
            append_number(s, o * refl[i * w + k]);
        }
        s += '\n';
    }
    return s;
}

RgbCsv read_rgb_csv(const std::string& path) {
    RgbCsv in;
    in.table = read_csv_table(path, CsvReadOptions{false, false});
    const std::vector<double>* col[3] = {&csv_column(in.table, "r"), &csv_column(in.table, "g"),
                                         &csv_column(in.table, "b")};
    const size_t n = in.table.x.size();
    in.rgb.resize(3 * n);
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) in.rgb[3 * i + k] = float((*col[k])[i]);
    return in;
}

namespace {

void check_working(const RgbCsv& in, const std::vector<float>& rgb_working) {
    if (rgb_working.size() != in.rgb.size())
        throw std::invalid_argument("invert_csv: " + std::to_string(rgb_working.size()) +
                                    " working-space values for " + std::to_string(in.rgb.size()) + " inputs");
}

}  // namespace

std::string invert_csv(const Inverter& inverter, const RgbCsv& in, const std::vector<float>& rgb_working) {
    check_working(in, rgb_working);
    std::vector<InverseResult> res(in.rgb.size() / 3);
    inverter.invert(rgb_working.data(), res.size(), res.data());
    return results_csv(in, res);
}

std::string results_csv(const RgbCsv& in, const std::vector<InverseResult>& res) {
    const size_t n = res.size();
    // Echo the cells as read (double), not the float copy.
    const std::vector<double>* col[3] = {&csv_column(in.table, "r"), &csv_column(in.table, "g"),
                                         &csv_column(in.table, "b")};

    std::string s = "r,g,b";
    for (const char* p : kParamNames) s += std::string(",") + p;
    s += ",occlusion,residual_de00,in_gamut";
    for (const char* p : kParamNames) s += std::string(",uncertainty_") + p;
    s += ",uncertainty_occlusion\n";
    for (size_t i = 0; i < n; ++i) {
        const InverseResult& r = res[i];
        for (int k = 0; k < 3; ++k) {
            if (k) s += ',';
            append_number(s, (*col[k])[i]);
        }
        for (double v : params_to_array(r.params)) {
            s += ',';
            append_number(s, v);
        }
        for (double v : {r.occlusion, r.residual_de00}) {
            s += ',';
            append_number(s, v);
        }
        s += r.in_gamut ? ",1" : ",0";
        for (double v : r.uncertainty) {
            s += ',';
            append_number(s, v);
        }
        s += ',';
        append_number(s, r.occlusion_uncertainty);
        s += '\n';
    }
    return s;
}

}  // namespace skinspace
