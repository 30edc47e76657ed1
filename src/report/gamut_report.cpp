#include "report/gamut_report.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "color/ciede2000.h"
#include "color/color_matcher.h"
#include "color/cielab.h"
#include "inverse/knn_index.h"
#include "report/spectral_metrics.h"

namespace skinspace {
namespace {

using nlohmann::json;

// A boolean voxel grid over a CIELAB box.
struct Occupancy {
    Eigen::Vector3d origin;  // lower corner of voxel (0,0,0)
    double edge = 1;
    std::array<int, 3> dims{};
    std::vector<unsigned char> v;
    size_t at(int i, int j, int k) const { return (size_t(i) * size_t(dims[1]) + size_t(j)) * size_t(dims[2]) + size_t(k); }
    bool voxel_of(const Eigen::Vector3d& lab, std::array<int, 3>& ijk) const {
        for (int c = 0; c < 3; ++c) {
            const double f = std::floor((lab[c] - origin[c]) / edge);
            if (!(f >= 0 && f < dims[c])) return false;
            ijk[size_t(c)] = int(f);
        }
        return true;
    }
    bool occupied(const Eigen::Vector3d& lab) const {
        std::array<int, 3> ijk{};
        return voxel_of(lab, ijk) && v[at(ijk[0], ijk[1], ijk[2])];
    }
    // Separable running max (dilate) or min (erode) with a cube of half-width r.
    void filter(int r, bool dilate) {
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<unsigned char> out(v.size());
            for (int i = 0; i < dims[0]; ++i)
                for (int j = 0; j < dims[1]; ++j)
                    for (int k = 0; k < dims[2]; ++k) {
                        std::array<int, 3> p{i, j, k};
                        const int c = p[size_t(axis)];
                        unsigned char acc = dilate ? 0 : 1;
                        for (int d = -r; d <= r; ++d) {
                            const int q = c + d;
                            // Outside the box counts as empty: erosion then clears the border.
                            unsigned char val = 0;
                            if (q >= 0 && q < dims[size_t(axis)]) {
                                p[size_t(axis)] = q;
                                val = v[at(p[0], p[1], p[2])];
                            }
                            acc = dilate ? std::max(acc, val) : std::min(acc, val);
                        }
                        out[at(i, j, k)] = acc;
                    }
            v.swap(out);
        }
    }
};

json histogram2d(const std::vector<float>& lab, int cx, int cy, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, double bin) {
    const int nx = std::max(1, int(std::ceil((hi[cx] - lo[cx]) / bin)));
    const int ny = std::max(1, int(std::ceil((hi[cy] - lo[cy]) / bin)));
    std::vector<std::vector<long long>> counts(size_t(nx), std::vector<long long>(size_t(ny), 0));
    for (size_t p = 0; p < lab.size() / 3; ++p) {
        const int ix = int(std::floor((lab[3 * p + size_t(cx)] - lo[cx]) / bin));
        const int iy = int(std::floor((lab[3 * p + size_t(cy)] - lo[cy]) / bin));
        if (ix >= 0 && ix < nx && iy >= 0 && iy < ny) ++counts[size_t(ix)][size_t(iy)];
    }
    std::vector<double> xe, ye;
    for (int i = 0; i <= nx; ++i) xe.push_back(lo[cx] + i * bin);
    for (int i = 0; i <= ny; ++i) ye.push_back(lo[cy] + i * bin);
    return json{{"x_edges", xe}, {"y_edges", ye}, {"counts", counts}};
}

constexpr double kItaLo = -90, kItaHi = 90, kItaBin = 5;

std::vector<double> ita_counts(const std::vector<double>& ita) {
    std::vector<double> c(size_t((kItaHi - kItaLo) / kItaBin), 0.0);
    for (double a : ita) {
        const int i = std::clamp(int(std::floor((a - kItaLo) / kItaBin)), 0, int(c.size()) - 1);
        c[size_t(i)] += 1;
    }
    return c;
}

}  // namespace

double ita_deg(const Eigen::Vector3d& lab) { return std::atan2(lab[0] - 50.0, lab[2]) * 180.0 / M_PI; }

std::vector<float> table_lab_cloud(const ForwardMap& fwd, int refine) {
    if (refine < 1) throw std::invalid_argument("gamut: refine = " + std::to_string(refine) + " must be >= 1");
    const Grid& g = fwd.table().grid;
    std::array<int, kParamCount> n{};
    size_t total = 1;
    for (int a = 0; a < kParamCount; ++a) {
        n[size_t(a)] = (g.axes[size_t(a)].nodes - 1) * refine + 1;
        total *= size_t(n[size_t(a)]);
    }
    std::vector<float> lab(3 * total);
    constexpr size_t chunk = 1 << 15;
    std::vector<SkinParams> p(chunk);
    std::vector<ForwardColor> c(chunk);
    for (size_t first = 0; first < total; first += chunk) {
        const size_t count = std::min(chunk, total - first);
        for (size_t i = 0; i < count; ++i) {
            size_t idx = first + i;
            WarpedParams u{};
            for (int a = kParamCount - 1; a >= 0; --a) {
                const size_t k = idx % size_t(n[size_t(a)]);
                idx /= size_t(n[size_t(a)]);
                const double t = n[size_t(a)] > 1 ? double(k) / double(n[size_t(a)] - 1) : 0.0;
                u[size_t(a)] = fwd.u_min(a) + t * (fwd.u_max(a) - fwd.u_min(a));
            }
            p[i] = fwd.from_warped(u);
        }
        fwd.colors(p.data(), count, c.data());
        for (size_t i = 0; i < count; ++i)
            for (int k = 0; k < 3; ++k) lab[3 * (first + i) + size_t(k)] = float(c[i].lab[k]);
    }
    return lab;
}

json gamut_report(const ReportTable& t, const std::vector<MeasuredSet>& sets, const GamutOptions& o) {
    if (!(o.voxel_de_ab > 0) || o.closing_voxels < 0 || o.knn < 1 || !(o.hist_bin_lab > 0))
        throw std::invalid_argument("gamut: voxel_de_ab and hist_bin_lab must be > 0, closing_voxels >= 0, knn >= 1");
    const std::vector<float> cloud = table_lab_cloud(*t.forward, o.refine);
    const size_t n_cloud = cloud.size() / 3;

    // Measured colours first: they widen the plotted box.
    std::vector<Eigen::MatrixX3d> set_lab;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (size_t p = 0; p < n_cloud; ++p)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], double(cloud[3 * p + size_t(c)]));
            hi[c] = std::max(hi[c], double(cloud[3 * p + size_t(c)]));
        }
    const Eigen::Vector3d table_lo = lo, table_hi = hi;
    for (const MeasuredSet& s : sets) {
        const ColorMatcher d65(s.spectra.wavelength_nm, "D65", "2");
        set_lab.push_back(xyz_to_lab_rows(d65.xyz(s.spectra.rows()), d65.white_xyz()));
        for (Eigen::Index r = 0; r < set_lab.back().rows(); ++r)
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], set_lab.back()(r, c));
                hi[c] = std::max(hi[c], set_lab.back()(r, c));
            }
    }

    // Occupancy grid over the table's box, padded by the closing radius plus one voxel.
    Occupancy occ;
    occ.edge = o.voxel_de_ab;
    const double pad = (o.closing_voxels + 1) * o.voxel_de_ab;
    occ.origin = table_lo - Eigen::Vector3d::Constant(pad);
    for (int c = 0; c < 3; ++c)
        occ.dims[size_t(c)] = int(std::ceil((table_hi[c] - table_lo[c] + 2 * pad) / o.voxel_de_ab)) + 1;
    occ.v.assign(size_t(occ.dims[0]) * size_t(occ.dims[1]) * size_t(occ.dims[2]), 0);
    for (size_t p = 0; p < n_cloud; ++p) {
        std::array<int, 3> ijk{};
        const Eigen::Vector3d lab(cloud[3 * p], cloud[3 * p + 1], cloud[3 * p + 2]);
        if (occ.voxel_of(lab, ijk)) occ.v[occ.at(ijk[0], ijk[1], ijk[2])] = 1;
    }
    if (o.closing_voxels > 0) {
        occ.filter(o.closing_voxels, true);
        occ.filter(o.closing_voxels, false);
    }
    size_t occupied = 0;
    for (unsigned char b : occ.v) occupied += b;

    std::vector<double> table_ita(n_cloud);
    for (size_t p = 0; p < n_cloud; ++p)
        table_ita[p] = ita_deg(Eigen::Vector3d(cloud[3 * p], cloud[3 * p + 1], cloud[3 * p + 2]));
    std::vector<double> ita_fraction = ita_counts(table_ita);
    for (double& f : ita_fraction) f /= double(std::max<size_t>(n_cloud, 1));
    std::vector<double> ita_edges;
    for (double e = kItaLo; e <= kItaHi + 1e-9; e += kItaBin) ita_edges.push_back(e);

    // Plot box: whole units, L* clipped to 0..100.
    Eigen::Vector3d box_lo, box_hi;
    for (int c = 0; c < 3; ++c) {
        box_lo[c] = std::floor(lo[c] / o.hist_bin_lab - 1) * o.hist_bin_lab;
        box_hi[c] = std::ceil(hi[c] / o.hist_bin_lab + 1) * o.hist_bin_lab;
    }
    box_lo[0] = std::max(0.0, box_lo[0]);
    box_hi[0] = std::min(100.0 + o.hist_bin_lab, box_hi[0]);

    json out;
    out["kind"] = "gamut";
    out["table"] = {{"path", t.path},
                    {"nodes", t.table->nodes()},
                    {"samples", n_cloud},
                    {"refine", o.refine},
                    {"voxel_de_ab", o.voxel_de_ab},
                    {"closing_voxels", o.closing_voxels},
                    {"occupied_voxels", occupied},
                    {"volume_de_ab3", double(occupied) * std::pow(o.voxel_de_ab, 3)},
                    {"lab_min", {table_lo[0], table_lo[1], table_lo[2]}},
                    {"lab_max", {table_hi[0], table_hi[1], table_hi[2]}},
                    {"density_lb", histogram2d(cloud, 2, 0, box_lo, box_hi, o.hist_bin_lab)},
                    {"density_ab", histogram2d(cloud, 1, 2, box_lo, box_hi, o.hist_bin_lab)},
                    {"ita", {{"edges", ita_edges}, {"fraction", ita_fraction}}}};
    out["plot_box"] = {{"lab_min", {box_lo[0], box_lo[1], box_lo[2]}}, {"lab_max", {box_hi[0], box_hi[1], box_hi[2]}}};
    out["ita_categories"] = json::array({{{"name", "very light"}, {"min_deg", 55}, {"max_deg", 90}},
                                         {{"name", "light"}, {"min_deg", 41}, {"max_deg", 55}},
                                         {{"name", "intermediate"}, {"min_deg", 28}, {"max_deg", 41}},
                                         {{"name", "tan"}, {"min_deg", 10}, {"max_deg", 28}},
                                         {{"name", "brown"}, {"min_deg", -30}, {"max_deg", 10}},
                                         {{"name", "dark"}, {"min_deg", -90}, {"max_deg", -30}}});
    out["settings"] = {{"illuminant", "D65"}, {"observer", "CIE 1931 2-degree"}, {"near_de00", o.near_de00},
                       {"knn", o.knn}, {"hist_bin_lab", o.hist_bin_lab}};

    const KnnIndex index(cloud);
    out["sets"] = json::array();
    for (size_t si = 0; si < sets.size(); ++si) {
        const MeasuredSet& s = sets[si];
        const Eigen::MatrixX3d& lab = set_lab[si];
        const size_t n = size_t(lab.rows());
        std::vector<double> nearest(n), ita(n);
        std::vector<bool> inside(n);
#pragma omp parallel for schedule(dynamic, 16)
        for (long long r = 0; r < (long long)n; ++r) {
            const Eigen::Vector3d l = lab.row(Eigen::Index(r)).transpose();
            const float q[3] = {float(l[0]), float(l[1]), float(l[2])};
            std::vector<size_t> idx(size_t(o.knn));
            std::vector<float> d2(size_t(o.knn));
            const size_t k = index.knn(q, size_t(o.knn), idx.data(), d2.data());
            double best = INFINITY;
            for (size_t j = 0; j < k; ++j) {
                const float* c = index.point(idx[j]);
                best = std::min(best, ciede2000(l, Eigen::Vector3d(c[0], c[1], c[2])));
            }
            nearest[size_t(r)] = best;
            ita[size_t(r)] = ita_deg(l);
            inside[size_t(r)] = occ.occupied(l);
        }
        const std::vector<double> counts = ita_counts(ita);
        std::vector<double> fraction(counts);
        for (double& f : fraction) f /= double(std::max<size_t>(n, 1));
        size_t n_inside = 0, n_near = 0;
        std::vector<std::vector<double>> lab_rows;
        for (size_t r = 0; r < n; ++r) {
            n_inside += inside[r];
            n_near += nearest[r] <= o.near_de00;
            lab_rows.push_back({lab(Eigen::Index(r), 0), lab(Eigen::Index(r), 1), lab(Eigen::Index(r), 2)});
        }
        out["sets"].push_back({{"label", s.label},
                               {"path", s.spectra.path},
                               {"count", n},
                               {"measured_range_nm", {s.measured_min_nm, s.measured_max_nm}},
                               {"names", s.spectra.names},
                               {"lab", lab_rows},
                               {"ita_deg", ita},
                               {"inside", inside},
                               {"nearest_de00", nearest},
                               {"count_inside", n_inside},
                               {"count_near", n_near},
                               {"coverage_inside", n ? double(n_inside) / double(n) : 0.0},
                               {"coverage_near", n ? double(n_near) / double(n) : 0.0},
                               {"nearest_de00_median", quantile(nearest, 0.5)},
                               {"nearest_de00_max", quantile(nearest, 1.0)},
                               {"ita_counts", counts},
                               {"ita_fraction", fraction},
                               {"notes", s.spectra.notes}});
    }
    return out;
}

}  // namespace skinspace
