#include "inverse/rgb_cache.h"
#include "core/input_limits.h"
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "core/atomic_file.h"
#include "core/checksum.h"

namespace skinspace {

namespace {

constexpr char kMagic[8] = {'S', 'K', 'R', 'G', 'B', 'C', 'C', 'H'};
// Lattice cells added around the table's colours on every axis, and the dilation of the
// solved region: the fit is still well defined a little outside the gamut (best match), and
// these points give the cells at the gamut's border a full set of corners.
constexpr int kPadCells = 2;
// Gate samples: a table with fewer nodes is sub-sampled in u so that its colours fill the
// chromaticity plane of the lattice without holes (the default table needs no sub-sampling).
constexpr double kGateSamples = 150000;
// Refinement residual above which other starts are tried (dE00): a third of the p99 target
// of issue 4, well above the median fit residual (~0.003 on the test table).
constexpr double kRetryDe00 = 0.1;
// Interpolation error at a cell's centre (dE00) up to which the cell is trusted without
// refinement (check_cells): the median closure target of issue 4.
constexpr double kCellCheckDe00 = 0.05;

// (w, c1, c2) of a positive linear sRGB colour.
Eigen::Vector3d lattice_coord(const Eigen::Vector3d& rgb) {
    Eigen::Vector3d l = rgb.array().log();
    return {(l[0] + l[1] + l[2]) / 3.0, l[0] - l[1], l[1] - l[2]};
}

Eigen::Vector3d lattice_rgb(double w, double c1, double c2) {
    double lg = w - (c1 - c2) / 3.0;
    return {std::exp(lg + c1), std::exp(lg), std::exp(lg - c2)};
}

// Table colours for the gate (positive channels only), as lattice coordinates.
std::vector<Eigen::Vector3d> gate_samples(const ForwardMap& forward) {
    const SkinTable& t = forward.table();
    std::vector<Eigen::Vector3d> out;
    int s = std::max(1, int(std::ceil(std::pow(kGateSamples / double(t.nodes()), 1.0 / kParamCount))));
    if (s == 1) {
        for (size_t i = 0; i < t.nodes(); ++i) {
            Eigen::Vector3d rgb(t.rgb_linear[3 * i], t.rgb_linear[3 * i + 1], t.rgb_linear[3 * i + 2]);
            if (rgb.minCoeff() > 0) out.push_back(lattice_coord(rgb));
        }
        return out;
    }
    std::array<int, kParamCount> m;
    size_t total = 1;
    for (int d = 0; d < kParamCount; ++d) {
        m[d] = (t.grid.axes[d].nodes - 1) * s + 1;
        total *= size_t(m[d]);
    }
    out.resize(total);
    std::vector<char> ok(total);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < long(total); ++i) {
        size_t rest = size_t(i);
        WarpedParams u;
        for (int d = kParamCount - 1; d >= 0; --d) {
            size_t j = rest % size_t(m[d]);
            rest /= size_t(m[d]);
            u[d] = forward.u_min(d) + (forward.u_max(d) - forward.u_min(d)) * double(j) / (m[d] - 1);
        }
        Eigen::Vector3d rgb = xyz_to_linear_srgb(forward.xyz_warped(u));
        ok[size_t(i)] = rgb.minCoeff() > 0;
        if (ok[size_t(i)]) out[size_t(i)] = lattice_coord(rgb);
    }
    size_t k = 0;
    for (size_t i = 0; i < total; ++i)
        if (ok[i]) out[k++] = out[i];
    out.resize(k);
    return out;
}

class Writer {
public:
    template <class T> void put(const T& v) { m_s.append(reinterpret_cast<const char*>(&v), sizeof v); }
    void put_bytes(const void* p, size_t n) { m_s.append(static_cast<const char*>(p), n); }
    std::string& str() { return m_s; }

private:
    std::string m_s;
};

class Reader {
public:
    Reader(const std::string& s, const std::string& path) : m_s(s), m_path(path) {}
    template <class T> T get() {
        T v;
        get_bytes(&v, sizeof v);
        return v;
    }
    void get_bytes(void* p, size_t n) {
        if (m_pos + n > m_s.size())
            throw std::runtime_error(m_path + ": truncated RGB cache (need " + std::to_string(m_pos + n) +
                                     " bytes, have " + std::to_string(m_s.size()) +
                                     "); rebuild it with `skinspace build-cache`");
        std::memcpy(p, m_s.data() + m_pos, n);
        m_pos += n;
    }
    size_t pos() const { return m_pos; }

private:
    const std::string& m_s;
    const std::string& m_path;
    size_t m_pos = 0;
};

// ln x in float for a positive, normal, finite x: |error| < 1.1e-7 (1 + |ln x|) (checked
// against double log over 1e-29 .. 1e29). x = m 2^e with m in [sqrt 1/2, sqrt 2), found in
// integer arithmetic on the bits (e = floor(log2(x / sqrt 1/2))); ln m = 2 atanh(s),
// s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^9 (truncation < 1e-9). No branches or
// float compares, so the block loop of lookup_batch vectorises; glibc's logf is a scalar call.
inline float ln_f(float x) {
    int32_t i;
    std::memcpy(&i, &x, sizeof i);
    const int32_t e = (i - 0x3f3504f3) >> 23;  // 0x3f3504f3 = bits of sqrt(1/2)
    const int32_t mi = i - e * (1 << 23);
    float m;
    std::memcpy(&m, &mi, sizeof m);
    const float s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
    const float series = 1.0f + s2 * (1.0f / 3 + s2 * (1.0f / 5 + s2 * (1.0f / 7 + s2 * (1.0f / 9))));
    return float(e) * 0.693147181f + 2.0f * s * series;
}

// e^x in float for x in [-87, 0] (ln o; clamped): relative error < 3e-7. x = k ln 2 + r,
// |r| <= ln2 / 2, degree-6 Taylor polynomial of e^r (remainder < 2e-7), 2^k from the bits.
inline float exp_neg_f(float x) {
    x = std::max(std::min(x, 0.0f), -87.0f);
    const int32_t k = int32_t(x * 1.44269504f - 0.5f);  // round to nearest (x <= 0)
    const float r = x - float(k) * 0.693147181f;
    const float p = 1.0f + r * (1.0f + r * (0.5f + r * (1.0f / 6 + r * (1.0f / 24 + r * (1.0f / 120 + r * (1.0f / 720))))));
    const int32_t bits = (k + 127) << 23;
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return p * scale;
}

inline int32_t bits_of(float x) {
    int32_t i;
    std::memcpy(&i, &x, sizeof i);
    return i;
}

// c ? a : b by bits (a ?: on floats keeps GCC's loop scalar under -ftrapping-math).
inline float select_f(int32_t c, float a, float b) {  // c: 0 or 1
    int32_t ia, ib;
    std::memcpy(&ia, &a, sizeof ia);
    std::memcpy(&ib, &b, sizeof ib);
    const int32_t mask = -c;
    const int32_t r = (ia & mask) | (ib & ~mask);
    float out;
    std::memcpy(&out, &r, sizeof out);
    return out;
}

inline float warp_inverse_f(Warp w, float u) {
    switch (w) {
        case Warp::Linear: return u;
        case Warp::Sqrt: return u * u;
        case Warp::Cbrt: return u * u * u;
        case Warp::QuarticRoot: return (u * u) * (u * u);
    }
    return u;
}

}  // namespace

uint64_t table_identity(const SkinTable& t) {
    uint64_t h = fnv1a64(&t.provenance.seed, sizeof t.provenance.seed);
    h = fnv1a64(t.provenance.created_utc, h);
    for (const Axis& a : t.grid.axes) {
        h = fnv1a64(a.name, h);
        int w = int(a.warp);
        h = fnv1a64(&w, sizeof w, h);
        h = fnv1a64(&a.min, sizeof a.min, h);
        h = fnv1a64(&a.max, sizeof a.max, h);
        h = fnv1a64(&a.nodes, sizeof a.nodes, h);
    }
    h = fnv1a64(t.wavelengths_nm.data(), t.wavelengths_nm.size() * sizeof(double), h);
    return fnv1a64(t.xyz.data(), t.xyz.size() * sizeof(float), h);
}

std::string cache_path_for(const std::string& table_path) { return table_path + ".cache"; }

void RgbCache::init_derived() {
    for (int k = 0; k < 3; ++k) {
        m_minf[k] = float(m_min[k]);
        m_inv_stepf[k] = float(1.0 / m_step[k]);
    }
    const size_t n = size_t(m_n);
    for (int c = 0; c < 8; ++c) m_corner[c] = (((c >> 2) & 1) * n * n + ((c >> 1) & 1) * n + (c & 1)) * kStride;
}

size_t RgbCache::solved_points() const {
    size_t s = 0;
    for (size_t i = 0; i < points(); ++i) s += m_x[i * kStride + 7] > 0;
    return s;
}

RgbCache RgbCache::build(const InverseMap& inverse, const RgbCacheOptions& opt) {
    if (opt.resolution < 4 || opt.resolution > 512)
        throw std::invalid_argument("RgbCache: resolution = " + std::to_string(opt.resolution) +
                                    " is outside [4, 512]");
    if (!(opt.min_occlusion > 0 && opt.min_occlusion <= 1))
        throw std::invalid_argument("RgbCache: min_occlusion = " + std::to_string(opt.min_occlusion) +
                                    " is outside (0, 1]");
    const ForwardMap& forward = inverse.forward();
    const SkinTable& t = forward.table();
    RgbCache c;
    c.m_n = opt.resolution;
    c.m_min_occlusion = opt.min_occlusion;
    c.m_in_gamut_de00 = inverse.options().in_gamut_de00;
    c.m_table_id = table_identity(t);
    c.m_inverse_id = inverse.identity();
    c.m_table_created = t.provenance.created_utc;
    for (int d = 0; d < kParamCount; ++d) c.m_warp[d] = t.grid.axes[d].warp;

    const std::vector<Eigen::Vector3d> samples = gate_samples(forward);
    if (samples.empty()) throw std::invalid_argument("RgbCache: the table has no colour with positive channels");
    Eigen::Vector3d lo = samples[0], hi = samples[0];
    for (const auto& q : samples) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
    }
    const double ln_omin = std::log(opt.min_occlusion);
    lo[0] += ln_omin;
    const int n = c.m_n;
    for (int k = 0; k < 3; ++k) {
        // A degenerate range (a one-colour table) still gets a cell of finite size.
        double range = std::max(hi[k] - lo[k], 1e-3);
        c.m_step[k] = range / double(n - 1 - 2 * kPadCells);
        c.m_min[k] = lo[k] - kPadCells * c.m_step[k];
    }
    c.init_derived();

    // Gate: per chromaticity cell, the w range of the table colours there, dilated.
    const size_t n2 = size_t(n) * size_t(n);
    std::vector<double> wmin(n2, INFINITY), wmax(n2, -INFINITY);
    auto cell = [&](double v, int k) {
        return std::clamp(int(std::lround((v - c.m_min[k]) / c.m_step[k])), 0, n - 1);
    };
    for (const auto& q : samples) {
        size_t j = size_t(cell(q[1], 1)) * n + size_t(cell(q[2], 2));
        wmin[j] = std::min(wmin[j], q[0]);
        wmax[j] = std::max(wmax[j], q[0]);
    }
    std::vector<double> dmin(n2, INFINITY), dmax(n2, -INFINITY);
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
            for (int da = -kPadCells; da <= kPadCells; ++da)
                for (int db = -kPadCells; db <= kPadCells; ++db) {
                    int a2 = a + da, b2 = b + db;
                    if (a2 < 0 || b2 < 0 || a2 >= n || b2 >= n) continue;
                    size_t j = size_t(a2) * n + size_t(b2), i = size_t(a) * n + size_t(b);
                    dmin[i] = std::min(dmin[i], wmin[j]);
                    dmax[i] = std::max(dmax[i], wmax[j]);
                }
    std::vector<size_t> todo;
    for (int iw = 0; iw < n; ++iw) {
        double w = c.m_min[0] + iw * c.m_step[0];
        for (size_t j = 0; j < n2; ++j) {
            if (!(dmax[j] >= dmin[j])) continue;
            if (w >= dmin[j] + ln_omin - kPadCells * c.m_step[0] && w <= dmax[j] + kPadCells * c.m_step[0])
                todo.push_back(size_t(iw) * n2 + j);
        }
    }
    c.m_x.assign(size_t(n) * n2 * kStride, 0.0f);
    c.m_aux.assign(size_t(n) * n2 * kAux, 0.0f);
    if (opt.progress)
        std::fprintf(stderr, "build-cache: %d^3 lattice, solving %zu points near the gamut\n", n, todo.size());
    std::atomic<size_t> done{0};
#pragma omp parallel for schedule(dynamic, 64)
    for (long i = 0; i < long(todo.size()); ++i) {
        const size_t p = todo[size_t(i)];
        InverseResult r = inverse.invert(c.point_rgb(p));
        WarpedParams u = forward.to_warped(r.params);
        float* x = &c.m_x[p * kStride];
        for (int d = 0; d < kParamCount; ++d) x[d] = float(u[d]);
        x[5] = float(std::log(r.occlusion));
        x[7] = 1.0f;
        float* a = &c.m_aux[p * kAux];
        for (int d = 0; d < kParamCount; ++d) a[d] = float(r.uncertainty[d]);
        a[kParamCount] = float(r.occlusion_uncertainty);
        a[kFitDims] = float(r.residual_de00);
        size_t k = ++done;
        if (opt.progress && k % (todo.size() / 10 + 1) == 0)
            std::fprintf(stderr, "build-cache: %zu / %zu points\n", k, todo.size());
    }
    c.continuation(inverse, todo, opt);
    c.check_cells(inverse, opt);
    return c;
}

Eigen::Vector3d RgbCache::point_rgb(size_t p) const {
    const size_t n = size_t(m_n), iw = p / (n * n), ic1 = (p / n) % n, ic2 = p % n;
    return lattice_rgb(m_min[0] + double(iw) * m_step[0], m_min[1] + double(ic1) * m_step[1],
                       m_min[2] + double(ic2) * m_step[2]);
}

void RgbCache::continuation(const InverseMap& inverse, const std::vector<size_t>& todo, const RgbCacheOptions& opt) {
    // The kNN start of each point picks its basin of the fit independently, so neighbours can
    // end in different local minima of the same cost. Each pass re-fits every point from its
    // own and its six neighbours' solutions and keeps the lowest cost (Jacobi: reads the
    // previous pass only, so the result does not depend on the thread count). Where the
    // global minimum itself jumps, the jump stays; check_cells() flags those cells.
    const ForwardMap& forward = inverse.forward();
    const InverseOptions& io = inverse.options();
    const long n = m_n, n2 = n * n;
    const long step[6] = {-n2, n2, -n, n, -1, 1};
    for (int pass = 0; pass < opt.continuation_passes; ++pass) {
        std::vector<float> prev = m_x;
        std::atomic<size_t> changed{0};
#pragma omp parallel for schedule(dynamic, 64)
        for (long i = 0; i < long(todo.size()); ++i) {
            const long p = long(todo[size_t(i)]);
            const long iw = p / n2, ic1 = (p / n) % n, ic2 = p % n;
            const long idx[3] = {iw, ic1, ic2};
            const Eigen::Vector3d rgb = point_rgb(size_t(p));
            const Eigen::Vector3d lab = xyz_to_lab(linear_srgb_to_xyz(rgb), forward.white_xyz());
            const FitPrior prior = inverse.prior_for(rgb);
            FitResult best;
            best.cost = INFINITY;
            int best_j = -1;
            for (int j = -1; j < 6; ++j) {
                long q = p;
                if (j >= 0) {
                    long t = idx[j / 2] + (j % 2 ? 1 : -1);
                    if (t < 0 || t >= n) continue;
                    q = p + step[j];
                }
                const float* xq = &prev[size_t(q) * kStride];
                if (xq[7] <= 0) continue;
                FitVector x0;
                for (int k = 0; k < kFitDims; ++k) x0[k] = double(xq[k]);
                FitResult f = refine_fit(forward, lab, x0, prior, io.max_iterations);
                // Strictly lower by a margin, so ties keep the point's own solution.
                if (f.cost < best.cost - (j >= 0 ? 1e-9 : 0.0)) {
                    best = f;
                    best_j = j;
                }
            }
            if (best_j < 0) continue;  // kept its own solution
            float* x = &m_x[size_t(p) * kStride];
            for (int k = 0; k < kFitDims; ++k) x[k] = float(best.x[k]);
            m_aux[size_t(p) * kAux + kFitDims] = float(ciede2000(best.lab, lab));
            ++changed;
        }
        if (opt.progress)
            std::fprintf(stderr, "build-cache: continuation pass %d: %zu points moved to a lower-cost basin\n",
                         pass + 1, changed.load());
        if (changed == 0) break;
    }
}

void RgbCache::check_cells(const InverseMap& inverse, const RgbCacheOptions& opt) {
    // A cell is trusted without refinement when its 8 corners are solved and in gamut and the
    // interpolated parameters at its centre reproduce the centre's colour within
    // kCellCheckDe00: this catches both a basin jump across the cell and a strongly curved
    // inverse. The flag sits in slot 6 of the cell's lower corner.
    const ForwardMap& forward = inverse.forward();
    const long n = m_n, n2 = n * n;
    std::atomic<size_t> good{0}, full{0};
#pragma omp parallel for schedule(dynamic, 16)
    for (long iw = 0; iw < n - 1; ++iw)
        for (long ic1 = 0; ic1 < n - 1; ++ic1)
            for (long ic2 = 0; ic2 < n - 1; ++ic2) {
                const size_t base = size_t(iw * n2 + ic1 * n + ic2);
                FitVector x = FitVector::Zero();
                bool all = true;
                double worst = 0;
                for (int c = 0; c < 8; ++c) {
                    const float* xc = &m_x[base * kStride + m_corner[c]];
                    if (xc[7] <= 0) {
                        all = false;
                        break;
                    }
                    for (int k = 0; k < kFitDims; ++k) x[k] += 0.125 * double(xc[k]);
                    worst = std::max(worst, double(m_aux[(base + m_corner[c] / kStride) * kAux + kFitDims]));
                }
                if (!all) continue;
                ++full;
                if (!(worst < m_in_gamut_de00)) continue;
                const Eigen::Vector3d rgb = lattice_rgb(m_min[0] + (double(iw) + 0.5) * m_step[0],
                                                        m_min[1] + (double(ic1) + 0.5) * m_step[1],
                                                        m_min[2] + (double(ic2) + 0.5) * m_step[2]);
                WarpedParams u;
                for (int d = 0; d < kParamCount; ++d) u[d] = x[d];
                const Eigen::Vector3d lab = xyz_to_lab(std::exp(x[kParamCount]) * forward.xyz_warped(u), forward.white_xyz());
                const Eigen::Vector3d target = xyz_to_lab(linear_srgb_to_xyz(rgb), forward.white_xyz());
                if (ciede2000(lab, target) <= kCellCheckDe00) {
                    m_x[base * kStride + 6] = 1.0f;
                    ++good;
                }
            }
    if (opt.progress)
        std::fprintf(stderr, "build-cache: %zu cells with 8 solved corners, %zu trusted without refinement\n",
                     full.load(), good.load());
}

void RgbCache::save(const std::string& path) const {
    Writer w;
    w.put_bytes(kMagic, sizeof kMagic);
    w.put(uint32_t(kRgbCacheFormatVersion));
    w.put(uint32_t(sizeof(float)));
    w.put(uint32_t(sizeof(double)));
    w.put(uint32_t(kStride));
    w.put(uint32_t(kAux));
    w.put(int32_t(m_n));
    for (int k = 0; k < 3; ++k) w.put(m_min[k]);
    for (int k = 0; k < 3; ++k) w.put(m_step[k]);
    w.put(m_min_occlusion);
    w.put(m_in_gamut_de00);
    for (Warp x : m_warp) w.put(uint8_t(x));
    w.put(m_table_id);
    w.put(m_inverse_id);
    w.put(uint32_t(m_table_created.size()));
    w.put_bytes(m_table_created.data(), m_table_created.size());
    w.put(uint64_t(m_x.size()));
    w.put(uint64_t(m_aux.size()));
    w.put_bytes(m_x.data(), m_x.size() * sizeof(float));
    w.put_bytes(m_aux.data(), m_aux.size() * sizeof(float));
    w.put(fnv1a64(w.str()));
    write_file_atomically(path, w.str());
}

RgbCache RgbCache::load(const std::string& path, const SkinTable& table, const InverseMap* inverse) {
    if (::access(path.c_str(), R_OK) != 0) throw std::runtime_error(path + ": cannot open the RGB cache; build it with `skinspace build-cache`");
    const std::string s = read_input_binary(path, InputKind::cache);  // bounded (core/input_limits.h)
    const std::string rebuild = "; rebuild it with `skinspace build-cache`";
    if (s.size() < sizeof kMagic || std::memcmp(s.data(), kMagic, sizeof kMagic) != 0)
        throw std::runtime_error(path + ": not a skinspace RGB cache (bad magic)" + rebuild);
    Reader r(s, path);
    char magic[8];
    r.get_bytes(magic, 8);
    uint32_t version = r.get<uint32_t>();
    if (version != uint32_t(kRgbCacheFormatVersion))
        throw std::runtime_error(path + ": RGB cache format version " + std::to_string(version) +
                                 ", this library reads version " + std::to_string(kRgbCacheFormatVersion) + rebuild);
    if (s.size() < r.pos() + sizeof(uint64_t))
        throw std::runtime_error(path + ": truncated RGB cache" + rebuild);
    uint64_t stored;
    std::memcpy(&stored, s.data() + s.size() - sizeof stored, sizeof stored);
    if (fnv1a64(s.data(), s.size() - sizeof stored) != stored)
        throw std::runtime_error(path + ": RGB cache checksum mismatch (file corrupt or truncated)" + rebuild);
    uint32_t fs = r.get<uint32_t>(), ds = r.get<uint32_t>(), stride = r.get<uint32_t>(), aux = r.get<uint32_t>();
    if (fs != sizeof(float) || ds != sizeof(double) || stride != uint32_t(kStride) || aux != uint32_t(kAux))
        throw std::runtime_error(path + ": RGB cache type sizes (float " + std::to_string(fs) + ", double " +
                                 std::to_string(ds) + ", stride " + std::to_string(stride) + ", aux " +
                                 std::to_string(aux) + ") do not match this build" + rebuild);
    RgbCache c;
    c.m_n = r.get<int32_t>();
    for (int k = 0; k < 3; ++k) c.m_min[k] = r.get<double>();
    for (int k = 0; k < 3; ++k) c.m_step[k] = r.get<double>();
    c.m_min_occlusion = r.get<double>();
    c.m_in_gamut_de00 = r.get<double>();
    for (Warp& x : c.m_warp) x = Warp(r.get<uint8_t>());
    c.m_table_id = r.get<uint64_t>();
    c.m_inverse_id = r.get<uint64_t>();
    c.m_table_created.resize(r.get<uint32_t>());
    r.get_bytes(c.m_table_created.data(), c.m_table_created.size());
    const uint64_t nx = r.get<uint64_t>(), na = r.get<uint64_t>();
    const uint64_t pts = uint64_t(c.m_n) * uint64_t(c.m_n) * uint64_t(c.m_n);
    if (c.m_n < 4 || c.m_n > 512 || nx != pts * kStride || na != pts * kAux)
        throw std::runtime_error(path + ": inconsistent RGB cache lattice (resolution " + std::to_string(c.m_n) + ")" +
                                 rebuild);
    c.m_x.resize(nx);
    c.m_aux.resize(na);
    r.get_bytes(c.m_x.data(), nx * sizeof(float));
    r.get_bytes(c.m_aux.data(), na * sizeof(float));
    const uint64_t id = table_identity(table);
    if (id != c.m_table_id)
        throw std::runtime_error(path + ": this RGB cache was built from another table (cache: table id " +
                                 hex64(c.m_table_id) + ", created " + c.m_table_created + "; given table: id " +
                                 hex64(id) + ", created " + table.provenance.created_utc +
                                 "); rebuild it with `skinspace build-cache --table TABLE`");
    for (int d = 0; d < kParamCount; ++d)
        if (c.m_warp[d] != table.grid.axes[d].warp)
            throw std::runtime_error(path + ": RGB cache warps differ from the table's" + rebuild);
    if (inverse && inverse->identity() != c.m_inverse_id)
        throw std::runtime_error(path + ": this RGB cache was solved by another inverse (cache: inverse id " +
                                 hex64(c.m_inverse_id) + ", this one: " + hex64(inverse->identity()) +
                                 ", e.g. an older skinspace or other fit options)" + rebuild);
    c.init_derived();
    return c;
}

bool RgbCache::interpolate(const float rgb[3], float acc[kStride], float w[8], size_t& base) const {
    const float r = rgb[0], g = rgb[1], b = rgb[2];
    if (!(r > 0 && g > 0 && b > 0)) return false;  // also NaN
    const float lr = std::log(r), lg = std::log(g), lb = std::log(b);
    const float q[3] = {(lr + lg + lb) * (1.0f / 3.0f), lr - lg, lg - lb};
    const float top = float(m_n - 1);
    size_t idx[3];
    float f[3];
    for (int k = 0; k < 3; ++k) {
        float t = (q[k] - m_minf[k]) * m_inv_stepf[k];
        if (!(t >= 0 && t <= top)) return false;  // also Inf
        int i = std::min(int(t), m_n - 2);
        idx[k] = size_t(i);
        f[k] = t - float(i);
    }
    const size_t n = size_t(m_n);
    base = (idx[0] * n + idx[1]) * n + idx[2];
    const float* x = &m_x[base * kStride];
    for (int k = 0; k < kStride; ++k) acc[k] = 0;
    for (int c = 0; c < 8; ++c) {
        w[c] = ((c & 4) ? f[0] : 1 - f[0]) * ((c & 2) ? f[1] : 1 - f[1]) * ((c & 1) ? f[2] : 1 - f[2]);
        const float* xc = x + m_corner[c];
        for (int k = 0; k < kStride; ++k) acc[k] += w[c] * xc[k];
    }
    return acc[7] > 0;
}

bool RgbCache::lookup(const float rgb[3], FitVector& x, bool* edge) const {
    float acc[kStride], w[8];
    size_t base;
    if (!interpolate(rgb, acc, w, base)) return false;
    const float inv = 1.0f / acc[7];
    for (int k = 0; k < kFitDims; ++k) x[k] = double(acc[k] * inv);
    if (edge) *edge = acc[7] < 0.9999f;
    return true;
}

bool RgbCache::lookup_uncertainty(const float rgb[3], float out[kFitDims]) const {
    float acc[kStride], w[8];
    size_t base = 0;
    if (!interpolate(rgb, acc, w, base)) return false;
    float a[kFitDims] = {};
    for (int c = 0; c < 8; ++c) {
        const size_t p = base * kStride + m_corner[c];
        if (m_x[p + 7] <= 0) continue;
        const float* ac = &m_aux[(p / kStride) * kAux];
        for (int k = 0; k < kFitDims; ++k) a[k] += w[c] * ac[k];
    }
    const float inv = 1.0f / acc[7];
    for (int k = 0; k < kFitDims; ++k) out[k] = a[k] * inv;
    return true;
}

void RgbCache::lookup_batch(const float* rgb, size_t n, CacheSample* out, float* uncertainty) const {
    // Blocks of kBlock colours: (1) lattice coordinates, vectorised (ln_f); (2) the 8-corner
    // gather, scalar; (3) natural parameters and occlusion.
    constexpr long kBlock = 256;
    const long blocks = (long(n) + kBlock - 1) / kBlock;
    const int32_t itop = bits_of(float(m_n - 1));
    const int32_t kTiny = bits_of(1e-30f), kHuge = bits_of(1e30f);
    const int imax = m_n - 2;
#pragma omp parallel for schedule(static)
    for (long blk = 0; blk < blocks; ++blk) {
        const long i0 = blk * kBlock, m = std::min<long>(kBlock, long(n) - i0);
        alignas(32) float f0[kBlock], f1[kBlock], f2[kBlock];
        alignas(32) int32_t cell[kBlock];
        alignas(32) float rr[kBlock], gg[kBlock], bb[kBlock];
        const float* in = rgb + 3 * i0;
        for (long j = 0; j < m; ++j) {
            rr[j] = in[3 * j];
            gg[j] = in[3 * j + 1];
            bb[j] = in[3 * j + 2];
        }
#pragma omp simd
        for (long j = 0; j < m; ++j) {
            const float r = rr[j], g = gg[j], b = bb[j];
            // In range (also rejects NaN, Inf, zero, negatives and denormals), and inside the
            // lattice, by integer compares of the float bits (monotonic for floats >= +0, and a
            // negative float or NaN falls outside): GCC keeps float compares and ?: as branches
            // under -ftrapping-math, so this keeps the loop branch-free and vectorised.
            const int32_t ir = bits_of(r), ig = bits_of(g), ib = bits_of(b);
            const int32_t okb = int32_t(ir > kTiny) & int32_t(ir < kHuge) & int32_t(ig > kTiny) & int32_t(ig < kHuge) &
                                int32_t(ib > kTiny) & int32_t(ib < kHuge);
            const float lr = ln_f(select_f(okb, r, 1.0f)), lg = ln_f(select_f(okb, g, 1.0f)),
                        lb = ln_f(select_f(okb, b, 1.0f));
            const float t0 = ((lr + lg + lb) * (1.0f / 3.0f) - m_minf[0]) * m_inv_stepf[0];
            const float t1 = (lr - lg - m_minf[1]) * m_inv_stepf[1];
            const float t2 = (lg - lb - m_minf[2]) * m_inv_stepf[2];
            const int32_t b0 = bits_of(t0), b1 = bits_of(t1), b2 = bits_of(t2);
            const int32_t inside = okb & int32_t(b0 >= 0) & int32_t(b0 <= itop) & int32_t(b1 >= 0) &
                                   int32_t(b1 <= itop) & int32_t(b2 >= 0) & int32_t(b2 <= itop);
            const float in_f = float(inside);
            // t is finite here (a rejected colour went through ln 1 = 0).
            const float s0 = t0 * in_f, s1 = t1 * in_f, s2 = t2 * in_f;
            int a0 = int(s0), a1 = int(s1), a2 = int(s2);
            a0 = a0 < imax ? a0 : imax;
            a1 = a1 < imax ? a1 : imax;
            a2 = a2 < imax ? a2 : imax;
            f0[j] = s0 - float(a0);
            f1[j] = s1 - float(a1);
            f2[j] = s2 - float(a2);
            const int32_t idx = int32_t((a0 * m_n + a1) * m_n + a2);
            cell[j] = (idx + 1) * inside - 1;
        }
        for (long j = 0; j < m; ++j) {
            CacheSample& s = out[i0 + j];
            float* unc = uncertainty ? uncertainty + size_t(i0 + j) * kFitDims : nullptr;
            if (cell[j] < 0) {
                for (float& p : s.params) p = NAN;
                s.occlusion = NAN;
                s.flags = 0;
                if (unc) std::fill(unc, unc + kFitDims, NAN);
                continue;
            }
            const size_t base = size_t(cell[j]);
            const float* x = &m_x[base * kStride];
            const float g0[2] = {1 - f0[j], f0[j]}, g1[2] = {1 - f1[j], f1[j]}, g2[2] = {1 - f2[j], f2[j]};
            Eigen::Array<float, kStride, 1> acc = Eigen::Array<float, kStride, 1>::Zero();
            for (int c = 0; c < 8; ++c) {
                const float w = g0[c >> 2] * g1[(c >> 1) & 1] * g2[c & 1];
                acc += w * Eigen::Map<const Eigen::Array<float, kStride, 1>>(x + m_corner[c]);
            }
            if (!(acc[7] > 0)) {
                for (float& p : s.params) p = NAN;
                s.occlusion = NAN;
                s.flags = 0;
                if (unc) std::fill(unc, unc + kFitDims, NAN);
                continue;
            }
            const float inv = 1.0f / acc[7];
            if (unc) {
                // Over the solved corners only (an unsolved point's aux is zero, its weight
                // excluded by the renormalisation below), as lookup_uncertainty.
                float a[kFitDims] = {};
                for (int c = 0; c < 8; ++c) {
                    const size_t pnt = base + m_corner[c] / kStride;
                    if (!(m_x[pnt * kStride + 7] > 0)) continue;
                    const float w = g0[c >> 2] * g1[(c >> 1) & 1] * g2[c & 1];
                    const float* ac = &m_aux[pnt * kAux];
                    for (int k = 0; k < kFitDims; ++k) a[k] += w * ac[k];
                }
                for (int k = 0; k < kFitDims; ++k) unc[k] = a[k] * inv;
            }
            for (int d = 0; d < kParamCount; ++d) s.params[d] = warp_inverse_f(m_warp[d], acc[d] * inv);
            s.occlusion = exp_neg_f(acc[5] * inv);
            s.flags = uint8_t(kCacheHit | (acc[7] < 0.9999f ? kCacheEdge : 0) | (x[6] > 0 ? kCacheTrusted : 0));
        }
    }
}

InverseResult RgbCache::invert(const InverseMap& inverse, const Eigen::Vector3d& rgb, CacheRefine mode,
                               bool fallback) const {
    const float q[3] = {float(rgb[0]), float(rgb[1]), float(rgb[2])};
    float acc[kStride], w[8];
    size_t base = 0;
    if (!rgb.allFinite() || !interpolate(q, acc, w, base)) {
        if (fallback) return inverse.invert(rgb);
        InverseResult r;
        r.params = array_to_params(inverse.options().prior.center_value);
        return r;
    }
    const ForwardMap& forward = inverse.forward();
    const float inv = 1.0f / acc[7];
    FitVector x0;
    for (int k = 0; k < kFitDims; ++k) x0[k] = double(acc[k] * inv);
    InverseResult r;
    const bool refine = mode == CacheRefine::always || (mode == CacheRefine::untrusted && !(m_x[base * kStride + 6] > 0));
    if (refine) {
        r = inverse.invert_from(rgb, x0);
        // The interpolated start can sit between two solution basins (see the header) and the
        // fit then stalls on a poor match; retry from the nearest solved corner, then by the
        // full FLANN path, keeping the best match. Only the few colours above kRetryDe00 pay.
        if (r.residual_de00 > kRetryDe00) {
            int best = -1;
            for (int c = 0; c < 8; ++c)
                if (m_x[base * kStride + m_corner[c] + 7] > 0 && (best < 0 || w[c] > w[best])) best = c;
            const float* xc = &m_x[base * kStride + m_corner[best]];
            FitVector x1;
            for (int k = 0; k < kFitDims; ++k) x1[k] = double(xc[k]);
            InverseResult r1 = inverse.invert_from(rgb, x1);
            if (r1.residual_de00 < r.residual_de00) r = r1;
        }
        if (r.residual_de00 > kRetryDe00 && fallback) {
            InverseResult r2 = inverse.invert(rgb);
            if (r2.residual_de00 < r.residual_de00) return r2;
        }
    } else {
        WarpedParams u;
        for (int d = 0; d < kParamCount; ++d) u[d] = x0[d];
        r.params = forward.from_warped(u);
        r.occlusion = std::exp(x0[kParamCount]);
        const Eigen::Vector3d lab_target = xyz_to_lab(linear_srgb_to_xyz(rgb), forward.white_xyz());
        const Eigen::Vector3d lab = xyz_to_lab(r.occlusion * forward.xyz_warped(u), forward.white_xyz());
        r.residual_de00 = ciede2000(lab, lab_target);
        if (!std::isfinite(r.residual_de00)) r.residual_de00 = kInvalidResidual;
        r.in_gamut = rgb.minCoeff() > 0 && r.residual_de00 < inverse.options().in_gamut_de00;
    }
    // Uncertainties: interpolated over the same solved corners.
    double a[kFitDims] = {};
    for (int c = 0; c < 8; ++c) {
        const size_t p = base * kStride + m_corner[c];
        if (m_x[p + 7] <= 0) continue;
        const float* ac = &m_aux[(p / kStride) * kAux];
        for (int k = 0; k < kFitDims; ++k) a[k] += double(w[c] * ac[k]);
    }
    for (int d = 0; d < kParamCount; ++d) r.uncertainty[d] = a[d] * inv;
    r.occlusion_uncertainty = a[kParamCount] * inv;
    return r;
}

void RgbCache::invert_batch(const InverseMap& inverse, const float* rgb, size_t n, InverseResult* out,
                            CacheRefine mode, bool fallback) const {
#pragma omp parallel for schedule(dynamic, 256)
    for (long i = 0; i < long(n); ++i)
        out[i] = invert(inverse, Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]), mode, fallback);
}

}  // namespace skinspace
