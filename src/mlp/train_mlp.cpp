#include "mlp/train_mlp.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "core/clock.h"
#include "core/paths.h"
#include "config/skin_prior.h"
#include "table/table_identity.h"
#include "mc/rng.h"

namespace skinspace {

namespace {

using MatF = DynMat<float>;
constexpr double kMinChannel = 1e-6;  // as skin_mlp.cpp

// Rng streams (one purpose each, so changing one option does not shift the others' draws).
enum Stream : uint64_t { kTones = 1, kInit = 2, kShuffle = 3, kOcclusion = 4, kDelta = 5, kStats = 6 };

double gaussian(mc::Rng& rng) {  // Box-Muller, one of the pair
    const double u1 = rng.uniform_open0(), u2 = rng.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void check(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("train-mlp: " + what);
}

void validate(const MlpTrainOptions& o) {
    check(o.samples >= 16 && o.samples <= 20000000,
          "samples = " + std::to_string(o.samples) + " is outside [16, 2e7]");
    check(o.typical_fraction >= 0 && o.typical_fraction <= 1,
          "typical_fraction = " + std::to_string(o.typical_fraction) + " is outside [0, 1]");
    check(o.decoder_epochs >= 0 && o.encoder_epochs >= 0, "epochs must be >= 0");
    check(o.batch >= 1 && size_t(o.batch) <= o.samples,
          "batch = " + std::to_string(o.batch) + " must be in [1, samples]");
    check(o.learning_rate > 0 && o.learning_rate < 1, "learning_rate = " + std::to_string(o.learning_rate) + " is outside (0, 1)");
    check(o.min_occlusion > 0 && o.min_occlusion <= 1,
          "min_occlusion = " + std::to_string(o.min_occlusion) + " is outside (0, 1]");
    check(o.box_min_occlusion > 0 && o.box_min_occlusion <= o.min_occlusion,
          "box_min_occlusion = " + std::to_string(o.box_min_occlusion) + " must be in (0, min_occlusion]");
    check(o.box_margin >= 0 && o.box_margin <= 0.5, "box_margin = " + std::to_string(o.box_margin) + " is outside [0, 0.5]");
    // (Each test also fails for NaN; the upper bounds refuse infinities.)
    check(o.loss.param >= 0 && o.loss.cycle >= 0 && o.loss.smooth >= 0 && o.loss.smooth_step > 0 &&
              std::isfinite(o.loss.param + o.loss.cycle + o.loss.smooth + o.loss.smooth_step),
          "loss weights must be finite and >= 0, and smooth_step > 0");
    check(o.color_weight >= 0 && std::isfinite(o.color_weight),
          "color_weight = " + std::to_string(o.color_weight) + " must be finite and >= 0");
    for (int h : o.encoder_hidden) check(h >= 1 && h <= 1024, "encoder hidden size " + std::to_string(h) + " outside 1..1024");
    for (int h : o.decoder_hidden) check(h >= 1 && h <= 1024, "decoder hidden size " + std::to_string(h) + " outside 1..1024");
}

std::vector<int> net_sizes(int in, const std::vector<int>& hidden, int out) {
    std::vector<int> s{in};
    s.insert(s.end(), hidden.begin(), hidden.end());
    s.push_back(out);
    return s;
}

double cosine_lr(double lr, long step, long steps) {
    const double f = steps <= 1 ? 0.0 : double(step) / double(steps - 1);
    return lr * (0.02 + 0.98 * 0.5 * (1 + std::cos(3.141592653589793 * f)));
}

std::array<double, 3> features(const double rgb[3]) {
    const double lr = std::log(std::max(rgb[0], kMinChannel)), lg = std::log(std::max(rgb[1], kMinChannel)),
                 lb = std::log(std::max(rgb[2], kMinChannel));
    return {(lr + lg + lb) / 3, lr - lg, lg - lb};
}

// The training tones and their targets, all as columns.
struct Data {
    MatF t;       // 5 x N: decoder inputs x in [-1, 1]
    MatF u;       // 5 x N warped
    MatF ln_rgb;  // 3 x N of the albedo (o = 1)
    MatF coef;    // C x N
};

Data make_data(const ForwardMap& f, const MlpTrainOptions& o, const MlpScaling& sc) {
    const SkinTable& tab = f.table();
    const size_t N = o.samples, C = size_t(tab.pca_components), W = tab.wavelengths();
    // The "typical" share is drawn where the inverse's prior puts skin: the table's skin prior
    // box when its model has one (config/skin_prior.h), else MODEL.md's typical box, so that the
    // encoder learns the same choice within each colour's family as the table inverse makes.
    std::array<double, 5> box_min = kTypicalSkinMin, box_max = kTypicalSkinMax;
    if (const auto prior = skin_prior_of_model_text(tab.provenance.model_toml, "the table's model"))
        box_min = prior->min, box_max = prior->max;
    std::array<double, 5> tlo, thi;
    for (int d = 0; d < 5; ++d) {
        const Axis& ax = tab.grid.axes[size_t(d)];
        tlo[size_t(d)] = warp_forward(ax.warp, std::clamp(box_min[size_t(d)], ax.min, ax.max));
        thi[size_t(d)] = warp_forward(ax.warp, std::clamp(box_max[size_t(d)], ax.min, ax.max));
    }
    std::vector<SkinParams> p(N);
    Data D;
    D.t.resize(5, Eigen::Index(N));
    D.u.resize(5, Eigen::Index(N));
    mc::Rng rng(o.seed, kTones, 0);
    for (size_t i = 0; i < N; ++i) {
        const bool typical = rng.uniform() < o.typical_fraction;
        WarpedParams u;
        for (int d = 0; d < 5; ++d) {
            const double lo = typical ? tlo[size_t(d)] : sc.box_lo[size_t(d)];
            const double hi = typical ? thi[size_t(d)] : sc.box_hi[size_t(d)];
            u[size_t(d)] = lo + rng.uniform() * (hi - lo);
            D.u(d, Eigen::Index(i)) = float(u[size_t(d)]);
            D.t(d, Eigen::Index(i)) =
                float(2 * (u[size_t(d)] - sc.box_lo[size_t(d)]) / (sc.box_hi[size_t(d)] - sc.box_lo[size_t(d)]) - 1);
        }
        p[i] = f.from_warped(u);
    }
    std::vector<ForwardColor> col(N);
    f.colors(p.data(), N, col.data());
    D.ln_rgb.resize(3, Eigen::Index(N));
    for (size_t i = 0; i < N; ++i)
        for (int k = 0; k < 3; ++k) D.ln_rgb(k, Eigen::Index(i)) = float(std::log(std::max(col[i].rgb_linear[k], kMinChannel)));
    // PCA coefficients by least squares on the basis: coef = (B B^T)^-1 B (ln R - mean).
    D.coef.resize(Eigen::Index(C), Eigen::Index(N));
    if (C > 0) {
        Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> B(tab.basis.data(),
                                                                                                  Eigen::Index(C), Eigen::Index(W));
        const Eigen::MatrixXd Bd = B.cast<double>();
        const Eigen::MatrixXf P = (Bd * Bd.transpose()).ldlt().solve(Bd).cast<float>();  // C x W
        constexpr size_t kChunk = 4096;
        std::vector<float> R(kChunk * W);
        for (size_t i0 = 0; i0 < N; i0 += kChunk) {
            const size_t m = std::min(kChunk, N - i0);
            f.spectra(p.data() + i0, m, R.data());
            Eigen::Map<Eigen::MatrixXf> Rm(R.data(), Eigen::Index(W), Eigen::Index(m));  // column per tone
            for (size_t j = 0; j < m; ++j)
                for (size_t w = 0; w < W; ++w)
                    Rm(Eigen::Index(w), Eigen::Index(j)) = std::log(std::max(Rm(Eigen::Index(w), Eigen::Index(j)), 1e-30f)) - tab.mean_ln_r[w];
            D.coef.middleCols(Eigen::Index(i0), Eigen::Index(m)) = P * Rm;
        }
    }
    return D;
}

}  // namespace

void validate_mlp_train_options(const MlpTrainOptions& options) { validate(options); }

std::string MlpTrainOptions::describe() const {
    std::ostringstream s;
    auto list = [](const std::vector<int>& v) {
        std::string r;
        for (int x : v) r += (r.empty() ? "" : ",") + std::to_string(x);
        return r;
    };
    s << "seed = " << seed << "\nencoder_hidden = " << list(encoder_hidden) << "\ndecoder_hidden = " << list(decoder_hidden)
      << "\nsamples = " << samples << "\ntypical_fraction = " << typical_fraction << "\ndecoder_epochs = " << decoder_epochs
      << "\nencoder_epochs = " << encoder_epochs << "\nbatch = " << batch << "\nlearning_rate = " << learning_rate
      << "\nmin_occlusion = " << min_occlusion << "\nbox_min_occlusion = " << box_min_occlusion
      << "\nbox_margin = " << box_margin << "\ncolor_weight = " << color_weight << "\nw_param = " << loss.param
      << "\nw_cycle = " << loss.cycle << "\nw_smooth = " << loss.smooth << "\nsmooth_step = " << loss.smooth_step << "\n";
    return s.str();
}

SkinMlp train_skin_mlp(const ForwardMap& f, const MlpTrainOptions& o, MlpTrainReport* report) {
    validate(o);
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const SkinTable& tab = f.table();
    if (tab.pca_components < 1)
        throw std::invalid_argument("train-mlp: the table stores full spectra (no PCA); the decoder needs a PCA table");
    const int C = tab.pca_components;

    SkinMlp m;
    m.table_id = table_identity(tab);
    m.table_created = tab.provenance.created_utc;
    m.wavelengths_nm = tab.wavelengths_nm;
    m.mean_ln_r = tab.mean_ln_r;
    m.basis = tab.basis;
    MlpScaling& sc = m.scaling;
    for (int d = 0; d < 5; ++d) {
        m.warp[size_t(d)] = tab.grid.axes[size_t(d)].warp;
        sc.box_lo[size_t(d)] = f.u_min(d);
        sc.box_hi[size_t(d)] = f.u_max(d);
    }
    sc.box_lo[5] = std::log(o.box_min_occlusion);
    sc.box_hi[5] = 0;
    for (int d = 0; d < 6; ++d) {
        const double span = sc.box_hi[size_t(d)] - sc.box_lo[size_t(d)];
        sc.out_lo[size_t(d)] = sc.box_lo[size_t(d)] - o.box_margin * span;
        sc.out_hi[size_t(d)] = sc.box_hi[size_t(d)] + o.box_margin * span;
    }

    const Data D = make_data(f, o, sc);
    const Eigen::Index N = Eigen::Index(o.samples);
    const double data_seconds = std::chrono::duration<double>(clock::now() - t0).count();

    // Decoder output standardisation and row weights (see train_mlp.h).
    const int outs = 3 + C;
    sc.dec_mean.assign(size_t(outs), 0);
    sc.dec_scale.assign(size_t(outs), 1);
    std::vector<double> row_weight(static_cast<size_t>(outs));
    for (int r = 0; r < outs; ++r) {
        const Eigen::RowVectorXf row = r < 3 ? D.ln_rgb.row(r) : D.coef.row(r - 3);
        const double mean = double(row.cast<double>().mean());
        const double var = (row.cast<double>().array() - mean).square().mean();
        sc.dec_mean[size_t(r)] = mean;
        sc.dec_scale[size_t(r)] = std::max(std::sqrt(var), 1e-8);
        row_weight[size_t(r)] = var * (r < 3 ? o.color_weight : 1.0 / double(tab.wavelengths()));
    }
    MatF Yd(outs, N);
    for (int r = 0; r < outs; ++r) {
        const Eigen::RowVectorXf row = r < 3 ? D.ln_rgb.row(r) : D.coef.row(r - 3);
        Yd.row(r) = ((row.array() - float(sc.dec_mean[size_t(r)])) / float(sc.dec_scale[size_t(r)])).matrix();
    }

    // Encoder input standardisation over one augmented draw.
    {
        mc::Rng rng(o.seed, kStats, 0);
        std::array<double, 3> s1{}, s2{};
        for (Eigen::Index i = 0; i < N; ++i) {
            const double lo = std::log(o.min_occlusion + (1 - o.min_occlusion) * rng.uniform());
            double rgb[3];
            for (int k = 0; k < 3; ++k) rgb[k] = std::exp(double(D.ln_rgb(k, i)) + lo);
            const auto x = features(rgb);
            for (int k = 0; k < 3; ++k) {
                s1[size_t(k)] += x[size_t(k)];
                s2[size_t(k)] += x[size_t(k)] * x[size_t(k)];
            }
        }
        for (int k = 0; k < 3; ++k) {
            sc.in_mean[size_t(k)] = s1[size_t(k)] / double(N);
            sc.in_scale[size_t(k)] = std::max(std::sqrt(std::max(s2[size_t(k)] / double(N) - sc.in_mean[size_t(k)] * sc.in_mean[size_t(k)], 0.0)), 1e-6);
        }
    }

    mc::Rng init(o.seed, kInit, 0);
    auto next = [&init]() { return init.next_u64(); };
    m.decoder = DenseNet<float>(net_sizes(5, o.decoder_hidden, outs));
    m.decoder.init(next);
    m.encoder = DenseNet<float>(net_sizes(3, o.encoder_hidden, 6));
    m.encoder.init(next);

    const Eigen::Index Bsz = o.batch;
    const Eigen::Index batches = N / Bsz;  // the remainder of each shuffle is left out
    std::vector<Eigen::Index> order(static_cast<size_t>(N));
    auto shuffle = [&](uint64_t stage, int epoch) {
        for (Eigen::Index i = 0; i < N; ++i) order[size_t(i)] = i;
        mc::Rng rng(o.seed, kShuffle, stage * 100000 + uint64_t(epoch));
        for (Eigen::Index i = N - 1; i > 0; --i) std::swap(order[size_t(i)], order[size_t(rng.next_u64() % uint64_t(i + 1))]);
    };

    MlpTrainReport rep;
    // Stage 1: decoder.
    {
        Adam<float> adam;
        std::vector<float> grad(m.decoder.parameter_count());
        MatF X(5, Bsz), Y(outs, Bsz);
        const long steps = long(o.decoder_epochs) * long(batches);
        long step = 0;
        for (int e = 0; e < o.decoder_epochs; ++e) {
            shuffle(1, e);
            double sum = 0;
            for (Eigen::Index b = 0; b < batches; ++b) {
                for (Eigen::Index j = 0; j < Bsz; ++j) {
                    const Eigen::Index i = order[size_t(b * Bsz + j)];
                    X.col(j) = D.t.col(i);
                    Y.col(j) = Yd.col(i);
                }
                sum += decoder_loss(m.decoder, X, Y, row_weight, grad.data());
                adam.apply(m.decoder.params(), grad, cosine_lr(o.learning_rate, step++, steps));
            }
            rep.decoder_loss = sum / double(batches);
            if (o.progress)
                std::fprintf(stderr, "train-mlp: decoder epoch %d/%d loss %.4g (%.1f s)\n", e + 1, o.decoder_epochs,
                             rep.decoder_loss, std::chrono::duration<double>(clock::now() - t0).count());
        }
    }
    // Stage 2: encoder through the frozen decoder.
    {
        Adam<float> adam;
        std::vector<float> grad(m.encoder.parameter_count());
        MatF X(3, Bsz), T(6, Bsz), L(3, Bsz), Dl(3, Bsz);
        std::vector<float> lno(static_cast<size_t>(N));
        const long steps = long(o.encoder_epochs) * long(batches);
        long step = 0;
        for (int e = 0; e < o.encoder_epochs; ++e) {
            shuffle(2, e);
            mc::Rng orng(o.seed, kOcclusion, uint64_t(e)), drng(o.seed, kDelta, uint64_t(e));
            for (Eigen::Index i = 0; i < N; ++i)
                lno[size_t(i)] = float(std::log(o.min_occlusion + (1 - o.min_occlusion) * orng.uniform()));
            EncoderLossParts sum;
            for (Eigen::Index b = 0; b < batches; ++b) {
                for (Eigen::Index j = 0; j < Bsz; ++j) {
                    const Eigen::Index i = order[size_t(b * Bsz + j)];
                    double rgb[3];
                    for (int k = 0; k < 3; ++k) {
                        L(k, j) = D.ln_rgb(k, i) + lno[size_t(i)];
                        rgb[k] = std::exp(double(L(k, j)));
                    }
                    const auto x = features(rgb);
                    for (int k = 0; k < 3; ++k) {
                        X(k, j) = float((x[size_t(k)] - sc.in_mean[size_t(k)]) / sc.in_scale[size_t(k)]);
                        Dl(k, j) = float(gaussian(drng));
                    }
                    for (int d = 0; d < 6; ++d) {
                        const double v = d < 5 ? double(D.u(d, i)) : double(lno[size_t(i)]);
                        T(d, j) = float((v - sc.out_lo[size_t(d)]) / (sc.out_hi[size_t(d)] - sc.out_lo[size_t(d)]));
                    }
                }
                const EncoderLossParts p = encoder_loss(m.encoder, m.decoder, sc, X, T, L, Dl, o.loss, grad.data());
                sum.param += p.param;
                sum.cycle += p.cycle;
                sum.smooth += p.smooth;
                adam.apply(m.encoder.params(), grad, cosine_lr(o.learning_rate, step++, steps));
            }
            rep.encoder_loss.param = sum.param / double(batches);
            rep.encoder_loss.cycle = sum.cycle / double(batches);
            rep.encoder_loss.smooth = sum.smooth / double(batches);
            if (o.progress)
                std::fprintf(stderr, "train-mlp: encoder epoch %d/%d loss param %.4g cycle %.4g smooth %.4g (%.1f s)\n",
                             e + 1, o.encoder_epochs, rep.encoder_loss.param, rep.encoder_loss.cycle,
                             rep.encoder_loss.smooth, std::chrono::duration<double>(clock::now() - t0).count());
        }
    }
    rep.seconds = std::chrono::duration<double>(clock::now() - t0).count();
    rep.data_seconds = data_seconds;
    m.provenance.seed = o.seed;
    m.provenance.train_seconds = rep.seconds;
    m.provenance.options = o.describe();
    m.provenance.code_version = version_string();
    m.provenance.created_utc = utc_now_iso8601();
    if (report) *report = rep;
    return m;
}

}  // namespace skinspace
