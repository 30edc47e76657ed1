#include "mlp/skin_mlp.h"
#include "core/input_limits.h"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/fast_math.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "table/table_identity.h"

namespace skinspace {

namespace {

constexpr char kMagic[8] = {'S', 'K', 'M', 'L', 'P', 'W', 'T', 'S'};
constexpr size_t kBlock = 256;  // colours per batched product (fits L2 with 64-wide layers)
// Channels at or below this are floored: ln stays finite, and such colours are far outside skin.
constexpr float kMinChannel = 1e-6f;

constexpr int kLanes = 32;  // samples per register tile of dense_layer (4 AVX2 vectors)

// One dense layer on a block of m samples, m a multiple of kLanes, feature-major (in[i * m + s]):
// out[j * m + s] = act(b_j + sum_i W_ji in[i * m + s]), act = tanh (hidden) or identity.
// Hand-written rather than an Eigen product: the build targets baseline x86-64, and this loop,
// compiled twice (SKINSPACE_SIMD_CLONES), runs AVX2 + FMA where the CPU has it.
// tanh(x) = 1 - 2 / (e^{2x} + 1); exp_f saturates (no Inf), so |x| large gives +-1 exactly.
SKINSPACE_SIMD_CLONES
void dense_layer(const float* W, const float* b, int rows, int cols, const float* in, int m, float* out, bool act) {
    // Tiles of kRows outputs x kLanes samples in registers: each input load feeds kRows FMAs.
    constexpr int kRows = 4;
    for (int j0 = 0; j0 < rows; j0 += kRows) {
        const int nr = std::min(kRows, rows - j0);
        for (int s0 = 0; s0 < m; s0 += kLanes) {
            float acc[kRows][kLanes];
            for (int r = 0; r < kRows; ++r)
                for (int s = 0; s < kLanes; ++s) acc[r][s] = r < nr ? b[j0 + r] : 0.0f;
            for (int i = 0; i < cols; ++i) {
                float w[kRows];
                for (int r = 0; r < kRows; ++r) w[r] = r < nr ? W[size_t(i) * size_t(rows) + size_t(j0 + r)] : 0.0f;
                const float* x = in + size_t(i) * size_t(m) + size_t(s0);
                for (int r = 0; r < kRows; ++r) {
#pragma omp simd
                    for (int s = 0; s < kLanes; ++s) acc[r][s] += w[r] * x[s];
                }
            }
            for (int r = 0; r < nr; ++r) {
                float* o = out + size_t(j0 + r) * size_t(m) + size_t(s0);
                if (act) {
#pragma omp simd
                    for (int s = 0; s < kLanes; ++s) o[s] = 1.0f - 2.0f / (fast::exp_f(2.0f * acc[r][s]) + 1.0f);
                } else {
                    for (int s = 0; s < kLanes; ++s) o[s] = acc[r][s];
                }
            }
        }
    }
}

// One net on a block of m samples (X: inputs x m, feature-major; m a multiple of kLanes) ->
// Y (outputs x m, feature-major).
void run_block(const DenseNet<float>& net, const float* X, int m, std::vector<float>& a, std::vector<float>& b,
               float* Y) {
    const float* in = X;
    for (int l = 0; l < net.layers(); ++l) {
        const int rows = net.sizes()[size_t(l) + 1], cols = net.sizes()[size_t(l)];
        const bool last = l + 1 == net.layers();
        std::vector<float>& dst = (l % 2 == 0) ? a : b;
        if (!last) dst.resize(size_t(rows) * size_t(m));
        float* out = last ? Y : dst.data();
        dense_layer(net.W(l).data(), net.b(l).data(), rows, cols, in, m, out, !last);
        in = out;
    }
}

void put_net(BinaryWriter& w, const DenseNet<float>& net) {
    w.put_vec(net.sizes());
    w.put_vec(net.params());
}

DenseNet<float> get_net(BinaryReader& r, int inputs, int outputs, const char* name) {
    std::vector<int> sizes = r.get_vec<int>(64);
    if (sizes.size() < 2 || sizes.front() != inputs || (outputs > 0 && sizes.back() != outputs))
        r.fail(std::string(name) + " has the wrong input / output sizes");
    for (int s : sizes)
        if (s < 1 || s > 4096) r.fail(std::string(name) + " layer size " + std::to_string(s) + " outside 1..4096");
    DenseNet<float> net(sizes);
    std::vector<float> p = r.get_vec<float>();
    if (p.size() != net.parameter_count()) r.fail(std::string(name) + " parameter count does not match its sizes");
    net.params() = std::move(p);
    return net;
}

}  // namespace

std::string mlp_path_for(const std::string& table_path) {
    std::string stem = table_path;
    const size_t slash = stem.find_last_of('/');
    const size_t dot = stem.find_last_of('.');
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) stem.resize(dot);
    return stem + "_mlp.bin";
}

void SkinMlp::encode(const float* rgb, size_t n, float* fit, bool* valid) const {
    const MlpScaling& sc = scaling;
    const long blocks = long((n + kBlock - 1) / kBlock);
#pragma omp parallel
    {
        std::vector<float> x(3 * kBlock, 0.0f), y(6 * kBlock), a, b;
#pragma omp for schedule(static)
        for (long blk = 0; blk < blocks; ++blk) {
            const size_t i0 = size_t(blk) * kBlock, m = std::min(kBlock, n - i0);
            const size_t mp = (m + kLanes - 1) / kLanes * kLanes;  // padded (lanes past m: stale, ignored)
            for (size_t j = 0; j < m; ++j) {
                const float* c = rgb + 3 * (i0 + j);
                const bool ok = std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]);
                if (valid) valid[i0 + j] = ok;
                const float lr = std::log(std::max(ok ? c[0] : 1.0f, kMinChannel));
                const float lg = std::log(std::max(ok ? c[1] : 1.0f, kMinChannel));
                const float lb = std::log(std::max(ok ? c[2] : 1.0f, kMinChannel));
                const float f[3] = {(lr + lg + lb) / 3.0f, lr - lg, lg - lb};
                for (int k = 0; k < 3; ++k) x[size_t(k) * mp + j] = float((f[k] - sc.in_mean[size_t(k)]) / sc.in_scale[size_t(k)]);
            }
            run_block(encoder, x.data(), int(mp), a, b, y.data());
            for (size_t j = 0; j < m; ++j) {
                float* out = fit + 6 * (i0 + j);
                for (int d = 0; d < 6; ++d) {
                    const float s = 1.0f / (1.0f + fast::exp_f(-y[size_t(d) * mp + j]));
                    const float v = float(sc.out_lo[size_t(d)]) + s * float(sc.out_hi[size_t(d)] - sc.out_lo[size_t(d)]);
                    out[d] = std::clamp(v, float(sc.box_lo[size_t(d)]), float(sc.box_hi[size_t(d)]));
                }
            }
        }
    }
}

void SkinMlp::estimate(const float* rgb, size_t n, SkinParams* params, double* occlusion, bool* valid_out) const {
    std::vector<float> fit(6 * n);
    std::vector<char> valid(n);
    encode(rgb, n, fit.data(), reinterpret_cast<bool*>(valid.data()));
    for (size_t i = 0; i < n; ++i) {
        ParamArray a;
        for (int d = 0; d < kParamCount; ++d)
            a[size_t(d)] = valid[i] ? warp_inverse(warp[size_t(d)], fit[6 * i + size_t(d)]) : invalid_params[size_t(d)];
        params[i] = array_to_params(a);
        occlusion[i] = valid[i] ? std::exp(double(fit[6 * i + 5])) : 1.0;
        if (valid_out) valid_out[i] = valid[i];
    }
}

void SkinMlp::decode(const float* u, size_t n, float* ln_rgb, float* spectra) const {
    const MlpScaling& sc = scaling;
    const int outs = decoder.outputs(), C = components();
    const size_t W = mean_ln_r.size();
    const long blocks = long((n + kBlock - 1) / kBlock);
#pragma omp parallel
    {
        std::vector<float> x(5 * kBlock, 0.0f), y(size_t(outs) * kBlock), a, b, coef(static_cast<size_t>(C));
#pragma omp for schedule(static)
        for (long blk = 0; blk < blocks; ++blk) {
            const size_t i0 = size_t(blk) * kBlock, m = std::min(kBlock, n - i0);
            const size_t mp = (m + kLanes - 1) / kLanes * kLanes;
            for (size_t j = 0; j < m; ++j)
                for (int d = 0; d < 5; ++d) {
                    double s = (u[5 * (i0 + j) + size_t(d)] - sc.box_lo[size_t(d)]) / (sc.box_hi[size_t(d)] - sc.box_lo[size_t(d)]);
                    s = std::isfinite(s) ? std::clamp(s, 0.0, 1.0) : 0.0;
                    x[size_t(d) * mp + j] = float(2 * s - 1);
                }
            run_block(decoder, x.data(), int(mp), a, b, y.data());
            for (size_t j = 0; j < m; ++j) {
                for (int k = 0; k < 3; ++k)
                    ln_rgb[3 * (i0 + j) + size_t(k)] =
                        float(y[size_t(k) * mp + j] * sc.dec_scale[size_t(k)] + sc.dec_mean[size_t(k)]);
                if (!spectra) continue;
                for (int c = 0; c < C; ++c)
                    coef[size_t(c)] = float(y[size_t(3 + c) * mp + j] * sc.dec_scale[size_t(3 + c)] + sc.dec_mean[size_t(3 + c)]);
                float* R = spectra + W * (i0 + j);
                for (size_t w = 0; w < W; ++w) {
                    float v = mean_ln_r[w];
                    for (int c = 0; c < C; ++c) v += coef[size_t(c)] * basis[size_t(c) * W + w];
                    R[w] = std::exp(v);
                }
            }
        }
    }
}

void SkinMlp::decode_params(const SkinParams* p, size_t n, float* ln_rgb, float* spectra) const {
    std::vector<float> u(5 * n);
    for (size_t i = 0; i < n; ++i) {
        const auto a = params_to_array(p[i]);
        for (int d = 0; d < 5; ++d) u[5 * i + size_t(d)] = float(warp_forward(warp[size_t(d)], a[size_t(d)]));
    }
    decode(u.data(), n, ln_rgb, spectra);
}

void SkinMlp::save(const std::string& path) const {
    BinaryWriter w;
    w.put_bytes(kMagic, sizeof kMagic);
    w.put<uint32_t>(kMlpFormatVersion);
    w.put<uint32_t>(sizeof(float));
    w.put<uint32_t>(sizeof(double));
    w.put<uint64_t>(table_id);
    w.put_str(table_created);
    put_net(w, encoder);
    put_net(w, decoder);
    for (double v : scaling.in_mean) w.put(v);
    for (double v : scaling.in_scale) w.put(v);
    for (double v : scaling.out_lo) w.put(v);
    for (double v : scaling.out_hi) w.put(v);
    for (double v : scaling.box_lo) w.put(v);
    for (double v : scaling.box_hi) w.put(v);
    w.put_vec(scaling.dec_mean);
    w.put_vec(scaling.dec_scale);
    for (Warp v : warp) w.put<int32_t>(int32_t(v));
    for (double v : invalid_params) w.put(v);
    w.put_vec(wavelengths_nm);
    w.put_vec(mean_ln_r);
    w.put_vec(basis);
    w.put<uint64_t>(provenance.seed);
    w.put(provenance.train_seconds);
    w.put_str(provenance.options);
    w.put_str(provenance.code_version);
    w.put_str(provenance.created_utc);
    w.put_checksum();
    write_file_atomically(path, w.bytes());
}

SkinMlp SkinMlp::load(const std::string& path, const SkinTable* table) {
    if (::access(path.c_str(), R_OK) != 0) throw std::runtime_error(path + ": cannot open MLP weights file; train one with `skinspace train-mlp -o " + path + "`");
    const std::string buf = read_input_binary(path, InputKind::weights);  // bounded (core/input_limits.h)
    if (buf.size() < sizeof kMagic + 8 || std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0)
        throw std::runtime_error(path + ": not an MLP weights file (no SKMLPWTS magic); train one with `skinspace train-mlp`");
    BinaryReader r(buf, buf.size() - 8, path, "MLP weights file", "; retrain with `skinspace train-mlp`");
    r.get<uint64_t>();  // magic (checked above)
    const uint32_t version = r.get<uint32_t>();
    if (version != kMlpFormatVersion)
        r.fail("format version " + std::to_string(version) + ", this build reads " + std::to_string(kMlpFormatVersion));
    if (r.get<uint32_t>() != sizeof(float) || r.get<uint32_t>() != sizeof(double)) r.fail("float / double sizes differ");
    if (!binary_checksum_ok(buf)) r.fail("checksum mismatch: the file is corrupt");
    SkinMlp m;
    m.table_id = r.get<uint64_t>();
    m.table_created = r.get_str();
    m.encoder = get_net(r, 3, 6, "encoder");
    m.decoder = get_net(r, 5, -1, "decoder");
    for (double& v : m.scaling.in_mean) v = r.get<double>();
    for (double& v : m.scaling.in_scale) v = r.get<double>();
    for (double& v : m.scaling.out_lo) v = r.get<double>();
    for (double& v : m.scaling.out_hi) v = r.get<double>();
    for (double& v : m.scaling.box_lo) v = r.get<double>();
    for (double& v : m.scaling.box_hi) v = r.get<double>();
    m.scaling.dec_mean = r.get_vec<double>();
    m.scaling.dec_scale = r.get_vec<double>();
    for (Warp& v : m.warp) {
        const int32_t k = r.get<int32_t>();
        if (k < 0 || k > int32_t(Warp::quartic_root)) r.fail("unknown warp code " + std::to_string(k));
        v = Warp(k);
    }
    for (double& v : m.invalid_params) v = r.get<double>();
    m.wavelengths_nm = r.get_vec<double>();
    m.mean_ln_r = r.get_vec<float>();
    m.basis = r.get_vec<float>();
    m.provenance.seed = r.get<uint64_t>();
    m.provenance.train_seconds = r.get<double>();
    m.provenance.options = r.get_str();
    m.provenance.code_version = r.get_str();
    m.provenance.created_utc = r.get_str();
    const size_t outs = size_t(m.decoder.outputs());
    if (m.scaling.dec_mean.size() != outs || m.scaling.dec_scale.size() != outs)
        r.fail("decoder scaling has the wrong size");
    if (m.mean_ln_r.size() != m.wavelengths_nm.size() || outs < 3 ||
        m.basis.size() != (outs - 3) * m.mean_ln_r.size())
        r.fail("PCA basis does not match the decoder's outputs");
    if (table && table_identity(*table) != m.table_id)
        throw std::runtime_error(path + ": MLP weights were trained on another table (created " + m.table_created +
                                 ", this one " + table->provenance.created_utc +
                                 "); retrain with `skinspace train-mlp --table TABLE -o " + path + "`");
    return m;
}

}  // namespace skinspace
