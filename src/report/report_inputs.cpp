#include "report/report_inputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "color/color_matcher.h"
#include "color/srgb.h"
#include "core/csv_table.h"
#include "core/format.h"
#include "inverse/cache_batch.h"
#include "inverse/maps_csv.h"
#include "report/spectral_metrics.h"

namespace skinspace {

MeasuredSet load_measured_set(const std::string& path) {
    // The range check needs the raw grid before read_spectra_csv's per-spectrum checks, which
    // would name only the first spectrum. Reading twice costs milliseconds.
    CsvReadOptions raw_options;
    raw_options.allow_empty_cells = true;
    const CsvTable raw = read_csv_table(path, raw_options);
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < raw.x.size(); ++i) {
        bool any = false;
        for (const auto& col : raw.columns) any = any || !std::isnan(col[i]);
        if (!any) continue;
        lo = std::min(lo, raw.x[i]);
        hi = std::max(hi, raw.x[i]);
    }
    if (!raw.columns.empty() && std::isfinite(lo) && (hi < kColorMinNm || lo > kColorMaxNm))
        throw std::runtime_error(path + ": measured set covers " + format_number(lo) + "-" + format_number(hi) +
                                 " nm, entirely outside 380-780 nm (the CIE colorimetric range every report "
                                 "needs for colour); give spectra with measured bands inside 380-780 nm");
    MeasuredSet set;
    set.spectra = read_spectra_csv(path);
    set.label = std::filesystem::path(path).stem().string();
    set.measured_min_nm = lo;
    set.measured_max_nm = hi;
    return set;
}

ReportTable make_report_table(std::shared_ptr<const SkinTable> table, const std::string& path) {
    ReportTable t;
    t.path = path;
    t.table = std::move(table);
    t.forward = std::make_shared<const ForwardMap>(t.table);
    return t;
}

ReportTable load_report_table(const std::string& path) {
    return make_report_table(load_map_table(path), path.empty() ? "lut/default.h5" : path);
}

void for_each_node_block(const SkinTable& table, size_t block_nodes,
                         const std::function<void(size_t, size_t, const float*)>& fn) {
    const size_t n = table.nodes(), w = table.wavelengths();
    block_nodes = std::max<size_t>(block_nodes, 1);
    std::vector<float> buf(std::min(n, block_nodes) * w);
    for (size_t first = 0; first < n; first += block_nodes) {
        const size_t count = std::min(block_nodes, n - first);
#pragma omp parallel for schedule(static)
        for (long long i = 0; i < (long long)count; ++i) table.spectrum(first + size_t(i), &buf[size_t(i) * w]);
        fn(first, count, buf.data());
    }
}

RecoveredSet recover_spectra(const InverseMap& inverse, const MeasuredSpectra& measured, const RgbCache* cache) {
    const ColorMatcher d65(measured.wavelength_nm, "D65", "2");
    RecoveredSet r;
    r.xyz_d65 = d65.xyz(measured.rows());
    const size_t n = measured.size();
    std::vector<float> rgb(3 * n);
    for (size_t s = 0; s < n; ++s) {
        const Eigen::Vector3d c = xyz_to_linear_srgb(r.xyz_d65.row(Eigen::Index(s)).transpose());
        for (int k = 0; k < 3; ++k) rgb[3 * s + size_t(k)] = float(c[k]);
    }
    r.inverse.resize(n);
    if (cache) invert_with_cache(inverse, *cache, CacheRefine::untrusted, rgb.data(), n, r.inverse.data());
    else inverse.invert_batch(rgb.data(), n, r.inverse.data());
    const ForwardMap& fwd = inverse.forward();
    const size_t w = fwd.table().wavelengths();
    r.spectra.resize(Eigen::Index(n), Eigen::Index(w));
    std::vector<double> spec(w);
    for (size_t s = 0; s < n; ++s) {
        fwd.spectrum(r.inverse[s].params, spec.data());
        for (size_t i = 0; i < w; ++i) r.spectra(Eigen::Index(s), Eigen::Index(i)) = r.inverse[s].occlusion * spec[i];
    }
    return r;
}

nlohmann::json distribution_summary(const std::vector<double>& v) {
    size_t n = 0;
    for (double x : v) n += !std::isnan(x);
    return {{"min", quantile(v, 0.0)},    {"p5", quantile(v, 0.05)}, {"q25", quantile(v, 0.25)},
            {"median", quantile(v, 0.5)}, {"q75", quantile(v, 0.75)}, {"p95", quantile(v, 0.95)},
            {"max", quantile(v, 1.0)},    {"n", n}};
}

std::vector<bool> measured_bands(const MeasuredSpectra& m, size_t s, double lo_nm, double hi_nm) {
    std::vector<bool> use(m.wavelength_nm.size());
    for (size_t i = 0; i < use.size(); ++i)
        use[i] = m.measured[s][i] && m.wavelength_nm[i] >= lo_nm && m.wavelength_nm[i] <= hi_nm;
    return use;
}

}  // namespace skinspace
