#pragma once
// The training losses of the skin MLP (skin_mlp.h), with their gradients, as templates so the
// tests check them in double against central finite differences while training runs in float.
//
// Coordinates (MlpScaling):
//   encoder input  x = ((w, c1, c2) - in_mean) / in_scale, with w = (ln r + ln g + ln b) / 3,
//                  c1 = ln r - ln g, c2 = ln g - ln b of linear sRGB (occlusion shifts w only);
//   encoder output s = sigmoid(z) in (0, 1)^6, v = out_lo + s (out_hi - out_lo): the five warped
//                  parameters u, then ln o. The sigmoid box [out_lo, out_hi] is the table's box
//                  [box_lo, box_hi] (u ranges, ln o in [ln o_min, 0]) widened by a margin, so
//                  that values on the box faces (o = 1, blood at its minimum) are reached
//                  without saturating the sigmoid; inference clamps v into the box;
//   decoder input  x = 2 (u - box_lo) / (box_hi - box_lo) - 1 (u in the box: x in [-1, 1]);
//   decoder output y, de-standardised as y * dec_scale + dec_mean: ln r, ln g, ln b of the
//                  unoccluded albedo, then the C PCA coefficients of ln R.
//
// Encoder loss per batch (means over the B samples):
//   param  w_param  * sum_d (s_d - t_d)^2                      supervision (true u and ln o, as s)
//   cycle  w_cycle  * sum_k (ln rgb_dec(u)_k + ln o - ln rgb_k)^2   decoder(encoder(rgb)) = rgb
//   smooth w_smooth * |(s(x + h delta) - s(x)) / h|^2           delta ~ N(0, I) per sample: an
//          unbiased finite-difference estimate of the squared Frobenius norm of ds/dx.
// The decoder is frozen here (its gradient is not accumulated).
// Decoder loss: sum_r row_weight_r (y_r - y_target_r)^2, mean over the batch.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "mlp/dense_net.h"

namespace skinspace {

struct MlpScaling {
    std::array<double, 3> in_mean{}, in_scale{{1, 1, 1}};
    std::array<double, 6> out_lo{}, out_hi{{1, 1, 1, 1, 1, 1}};  // encoder sigmoid box (u, ln o)
    std::array<double, 6> box_lo{}, box_hi{{1, 1, 1, 1, 1, 1}};  // the table's box (u, ln o)
    std::vector<double> dec_mean, dec_scale;                      // 3 + C
};

struct EncoderLossWeights {
    double param = 1.0;
    double cycle = 100.0;
    double smooth = 1e-3;
    double smooth_step = 0.02;  // h, in standardised input units
};

struct EncoderLossParts {
    double param = 0, cycle = 0, smooth = 0;
    double total() const { return param + cycle + smooth; }
};

template <typename T>
using DynMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

// X: 3 x B encoder inputs; target: 6 x B; ln_rgb: 3 x B (of the input, occlusion included);
// delta: 3 x B. grad (encoder.parameter_count(), may be null) is overwritten.
template <typename T>
EncoderLossParts encoder_loss(const DenseNet<T>& enc, const DenseNet<T>& dec, const MlpScaling& sc,
                              const DynMat<T>& X, const DynMat<T>& target, const DynMat<T>& ln_rgb,
                              const DynMat<T>& delta, const EncoderLossWeights& w, T* grad) {
    using Mat = DynMat<T>;
    const Eigen::Index B = X.cols();
    const T inv_b = T(1) / T(B);
    typename DenseNet<T>::ForwardCache c1, c2, cd;
    enc.forward(X, c1);
    const Mat S = (T(1) / (T(1) + (-c1.a.back().array()).exp())).matrix();
    EncoderLossParts parts;
    Mat dS = Mat::Zero(6, B);
    if (w.param > 0) {
        const Mat r = S - target;
        parts.param = double(w.param * r.squaredNorm() * inv_b);
        dS += T(2 * w.param) * inv_b * r;
    }
    if (w.cycle > 0) {
        // x_d = a_d s_d + c_d (see the coordinates above)
        Mat din(5, B);
        std::array<T, 5> a;
        for (int d = 0; d < 5; ++d) {
            const double bs = sc.box_hi[size_t(d)] - sc.box_lo[size_t(d)];
            a[size_t(d)] = T(2 * (sc.out_hi[size_t(d)] - sc.out_lo[size_t(d)]) / bs);
            const T c = T(2 * (sc.out_lo[size_t(d)] - sc.box_lo[size_t(d)]) / bs - 1);
            din.row(d) = (S.row(d).array() * a[size_t(d)] + c).matrix();
        }
        const T o_span = T(sc.out_hi[5] - sc.out_lo[5]), o_lo = T(sc.out_lo[5]);
        dec.forward(din, cd);
        const Mat& Y = cd.a.back();
        Mat r(3, B);
        for (int k = 0; k < 3; ++k)
            r.row(k) = (Y.row(k).array() * T(sc.dec_scale[size_t(k)]) + T(sc.dec_mean[size_t(k)]) + o_lo +
                        o_span * S.row(5).array() - ln_rgb.row(k).array())
                           .matrix();
        parts.cycle = double(w.cycle * r.squaredNorm() * inv_b);
        const Mat dr = T(2 * w.cycle) * inv_b * r;
        Mat dY = Mat::Zero(Y.rows(), B);
        for (int k = 0; k < 3; ++k) dY.row(k) = dr.row(k) * T(sc.dec_scale[size_t(k)]);
        dS.row(5) += o_span * dr.colwise().sum();
        Mat dDin;
        dec.backward(cd, dY, nullptr, &dDin);
        for (int d = 0; d < 5; ++d) dS.row(d) += a[size_t(d)] * dDin.row(d);
    }
    Mat dZ2, S2;
    if (w.smooth > 0) {
        const T h = T(w.smooth_step);
        enc.forward(X + h * delta, c2);
        S2 = (T(1) / (T(1) + (-c2.a.back().array()).exp())).matrix();
        const Mat diff = (S2 - S) / h;
        parts.smooth = double(w.smooth * diff.squaredNorm() * inv_b);
        const Mat dS2 = T(2 * w.smooth) * inv_b / h * diff;
        dS -= dS2;
        dZ2 = (dS2.array() * S2.array() * (T(1) - S2.array())).matrix();
    }
    if (grad) {
        std::fill(grad, grad + enc.parameter_count(), T(0));
        const Mat dZ = (dS.array() * S.array() * (T(1) - S.array())).matrix();
        enc.backward(c1, dZ, grad, nullptr);
        if (w.smooth > 0) enc.backward(c2, dZ2, grad, nullptr);
    }
    return parts;
}

// X: 5 x B decoder inputs (x above); target: outputs x B standardised; row_weight: outputs.
template <typename T>
double decoder_loss(const DenseNet<T>& dec, const DynMat<T>& X, const DynMat<T>& target,
                    const std::vector<double>& row_weight, T* grad) {
    using Mat = DynMat<T>;
    typename DenseNet<T>::ForwardCache c;
    dec.forward(X, c);
    const T inv_b = T(1) / T(X.cols());
    Mat r = c.a.back() - target;
    double loss = 0;
    for (Eigen::Index k = 0; k < r.rows(); ++k) {
        loss += row_weight[size_t(k)] * double(r.row(k).squaredNorm());
        r.row(k) *= T(row_weight[size_t(k)]);
    }
    if (grad) {
        std::fill(grad, grad + dec.parameter_count(), T(0));
        dec.backward(c, (T(2) * inv_b * r).eval(), grad, nullptr);
    }
    return loss * double(inv_b);
}

}  // namespace skinspace
