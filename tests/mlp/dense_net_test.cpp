// Gradients of DenseNet and of the MLP losses (mlp_loss.h) against central finite differences,
// in double: every parameter of small nets, and the encoder loss with all three terms on.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mc/rng.h"
#include "mlp/dense_net.h"
#include "mlp/mlp_loss.h"

namespace skinspace {
namespace {

using MatD = DynMat<double>;
constexpr double kStep = 1e-6;
// Central differences with h = 1e-6 in double are good to ~1e-8 relative; 1e-5 leaves room for
// the curvature of tanh at this scale.
constexpr double kRelTolerance = 1e-5;

MatD random_matrix(mc::Rng& rng, int rows, int cols, double scale = 1.0) {
    MatD m(rows, cols);
    for (int j = 0; j < cols; ++j)
        for (int i = 0; i < rows; ++i) m(i, j) = scale * (2 * rng.uniform() - 1);
    return m;
}

// Checks the analytic gradient `g` of `loss` (a function of the params vector) per entry.
template <typename Loss>
void check_gradient(std::vector<double>& params, const std::vector<double>& g, Loss&& loss, const char* what) {
    double scale = 0;
    for (double v : g) scale = std::max(scale, std::abs(v));
    ASSERT_GT(scale, 0) << what;
    for (size_t i = 0; i < params.size(); ++i) {
        const double p0 = params[i];
        params[i] = p0 + kStep;
        const double lp = loss();
        params[i] = p0 - kStep;
        const double lm = loss();
        params[i] = p0;
        const double fd = (lp - lm) / (2 * kStep);
        EXPECT_NEAR(g[i], fd, kRelTolerance * scale) << what << " parameter " << i;
    }
}

TEST(DenseNet, ParameterAndInputGradientsMatchFiniteDifferences) {
    mc::Rng rng(7, 0, 0);
    DenseNet<double> net({3, 5, 4, 2});
    net.init([&] { return rng.next_u64(); });
    for (double& p : net.params()) p += 0.1 * (2 * rng.uniform() - 1);  // non-zero biases too
    MatD X = random_matrix(rng, 3, 6), R = random_matrix(rng, 2, 6);
    auto loss = [&] { return (net.forward(X).array() * R.array()).sum(); };
    typename DenseNet<double>::ForwardCache c;
    net.forward(X, c);
    std::vector<double> g(net.parameter_count(), 0.0);
    MatD dX;
    net.backward(c, R, g.data(), &dX);
    check_gradient(net.params(), g, loss, "dense net");
    for (int j = 0; j < X.cols(); ++j)
        for (int i = 0; i < X.rows(); ++i) {
            const double x0 = X(i, j);
            X(i, j) = x0 + kStep;
            const double lp = loss();
            X(i, j) = x0 - kStep;
            const double lm = loss();
            X(i, j) = x0;
            EXPECT_NEAR(dX(i, j), (lp - lm) / (2 * kStep), 1e-6) << "input " << i << "," << j;
        }
}

MlpScaling test_scaling(int C) {
    MlpScaling sc;
    sc.in_mean = {-1.5, 0.3, 0.2};
    sc.in_scale = {0.8, 0.2, 0.3};
    for (int d = 0; d < 6; ++d) {
        sc.box_lo[size_t(d)] = 0.1 * d;
        sc.box_hi[size_t(d)] = 0.1 * d + 0.5 + 0.1 * d;
        sc.out_lo[size_t(d)] = sc.box_lo[size_t(d)] - 0.03;
        sc.out_hi[size_t(d)] = sc.box_hi[size_t(d)] + 0.03;
    }
    sc.box_lo[5] = std::log(0.1);
    sc.box_hi[5] = 0;
    sc.out_lo[5] = sc.box_lo[5] - 0.1;
    sc.out_hi[5] = 0.1;
    for (int r = 0; r < 3 + C; ++r) {
        sc.dec_mean.push_back(-1.0 + 0.1 * r);
        sc.dec_scale.push_back(0.5 + 0.05 * r);
    }
    return sc;
}

TEST(MlpLoss, EncoderLossGradientMatchesFiniteDifferences) {
    mc::Rng rng(11, 0, 0);
    const int C = 2, B = 7;
    DenseNet<double> enc({3, 6, 5, 6}), dec({5, 7, 3 + C});
    enc.init([&] { return rng.next_u64(); });
    dec.init([&] { return rng.next_u64(); });
    const MlpScaling sc = test_scaling(C);
    MatD X = random_matrix(rng, 3, B), T = (random_matrix(rng, 6, B).array() * 0.5 + 0.5).matrix();
    MatD L = random_matrix(rng, 3, B), Dl = random_matrix(rng, 3, B);
    EncoderLossWeights w;
    w.param = 1.3;
    w.cycle = 0.7;
    w.smooth = 0.05;
    w.smooth_step = 0.1;
    std::vector<double> g(enc.parameter_count());
    const EncoderLossParts parts = encoder_loss(enc, dec, sc, X, T, L, Dl, w, g.data());
    EXPECT_GT(parts.param, 0);
    EXPECT_GT(parts.cycle, 0);
    EXPECT_GT(parts.smooth, 0);
    auto loss = [&] { return encoder_loss<double>(enc, dec, sc, X, T, L, Dl, w, nullptr).total(); };
    check_gradient(enc.params(), g, loss, "encoder loss");
}

TEST(MlpLoss, DecoderLossGradientMatchesFiniteDifferences) {
    mc::Rng rng(13, 0, 0);
    DenseNet<double> dec({5, 8, 4});
    dec.init([&] { return rng.next_u64(); });
    MatD X = random_matrix(rng, 5, 9), Y = random_matrix(rng, 4, 9);
    const std::vector<double> rw = {3.0, 1.0, 0.5, 0.25};
    std::vector<double> g(dec.parameter_count());
    decoder_loss(dec, X, Y, rw, g.data());
    auto loss = [&] { return decoder_loss<double>(dec, X, Y, rw, nullptr); };
    check_gradient(dec.params(), g, loss, "decoder loss");
}

TEST(DenseNet, RejectsBadSizes) {
    EXPECT_THROW(DenseNet<float>({3}), std::invalid_argument);
    EXPECT_THROW(DenseNet<float>({3, 0, 2}), std::invalid_argument);
    DenseNet<float> net({3, 2});
    EXPECT_THROW(net.forward(DynMat<float>::Zero(4, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
