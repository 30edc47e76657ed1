#pragma once
// DenseNet<T>: a fully connected network, tanh on every hidden layer, linear output, with
// hand-written backpropagation. Samples are columns: a batch is an (inputs x B) matrix.
//
//   a_0 = X,  a_l = tanh(W_l a_{l-1} + b_l)  (l < L),  Y = W_L a_{L-1} + b_L
//
// Parameters live in one flat vector (per layer: W, outputs x inputs, column-major; then b), so the optimiser and the weights file see one array; W(l) / b(l) are maps
// into it. backward() accumulates d loss / d parameters into a flat gradient of the same layout
// and optionally returns d loss / d X (for losses that pass through the net's input, e.g. the
// cycle loss through the decoder). Checked against central finite differences in
// tests/mlp/dense_net_test.cpp.
//
// Determinism: Eigen's products are evaluated single-threaded in this stage
// (EIGEN_DONT_PARALLELIZE), so equal inputs give bitwise-equal outputs on one machine.
// Thread-safety: const methods are safe concurrently; a ForwardCache belongs to one caller.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace skinspace {

template <typename T>
class DenseNet {
public:
    using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    using MapMat = Eigen::Map<Mat>;
    using CMapMat = Eigen::Map<const Mat>;
    using MapVec = Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>;
    using CMapVec = Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>;

    DenseNet() = default;
    // sizes: inputs, hidden..., outputs (>= 2 entries, each >= 1). Parameters zero.
    explicit DenseNet(std::vector<int> sizes) : m_sizes(std::move(sizes)) {
        if (m_sizes.size() < 2) throw std::invalid_argument("DenseNet: need at least an input and an output size");
        size_t off = 0;
        for (size_t l = 0; l + 1 < m_sizes.size(); ++l) {
            if (m_sizes[l] < 1 || m_sizes[l + 1] < 1)
                throw std::invalid_argument("DenseNet: layer size " + std::to_string(std::min(m_sizes[l], m_sizes[l + 1])) +
                                            " must be >= 1");
            m_offset.push_back(off);
            off += size_t(m_sizes[l + 1]) * (size_t(m_sizes[l]) + 1);
        }
        m_params.assign(off, T(0));
    }

    const std::vector<int>& sizes() const { return m_sizes; }
    int inputs() const { return m_sizes.front(); }
    int outputs() const { return m_sizes.back(); }
    int layers() const { return int(m_sizes.size()) - 1; }
    std::vector<T>& params() { return m_params; }
    const std::vector<T>& params() const { return m_params; }
    size_t parameter_count() const { return m_params.size(); }

    MapMat W(int l, T* base) const { return MapMat(base + m_offset[size_t(l)], m_sizes[size_t(l) + 1], m_sizes[size_t(l)]); }
    CMapMat W(int l) const { return CMapMat(m_params.data() + m_offset[size_t(l)], m_sizes[size_t(l) + 1], m_sizes[size_t(l)]); }
    CMapVec b(int l) const {
        return CMapVec(m_params.data() + m_offset[size_t(l)] + size_t(m_sizes[size_t(l) + 1]) * m_sizes[size_t(l)],
                       m_sizes[size_t(l) + 1]);
    }
    MapVec b(int l, T* base) const {
        return MapVec(base + m_offset[size_t(l)] + size_t(m_sizes[size_t(l) + 1]) * m_sizes[size_t(l)], m_sizes[size_t(l) + 1]);
    }

    // Glorot-uniform weights, zero biases, from a 64-bit generator `next` (callable returning
    // uint64_t): the same generator state gives the same weights on every platform.
    template <typename Next>
    void init(Next&& next) {
        std::fill(m_params.begin(), m_params.end(), T(0));
        for (int l = 0; l < layers(); ++l) {
            const double a = std::sqrt(6.0 / double(m_sizes[size_t(l)] + m_sizes[size_t(l) + 1]));
            MapMat w = W(l, m_params.data());
            for (Eigen::Index j = 0; j < w.cols(); ++j)
                for (Eigen::Index i = 0; i < w.rows(); ++i)
                    w(i, j) = T(a * (2.0 * double(next() >> 11) * 0x1.0p-53 - 1.0));
        }
    }

    struct ForwardCache {
        std::vector<Mat> a;  // a[0] = X, a[l] = hidden activations, a[L] = Y
    };

    // Y = net(X); keeps the activations for backward().
    void forward(const Mat& X, ForwardCache& c) const {
        check_input(X);
        c.a.resize(size_t(layers()) + 1);
        c.a[0] = X;
        for (int l = 0; l < layers(); ++l) {
            Mat z = W(l) * c.a[size_t(l)];
            z.colwise() += b(l);
            if (l + 1 < layers()) z = z.array().tanh().matrix();
            c.a[size_t(l) + 1] = std::move(z);
        }
    }
    Mat forward(const Mat& X) const {
        ForwardCache c;
        forward(X, c);
        return std::move(c.a.back());
    }

    // Given dY = d loss / d Y (outputs x B): adds d loss / d params into grad (parameter_count()
    // values; may be null to skip) and writes d loss / d X into dX (may be null).
    void backward(const ForwardCache& c, const Mat& dY, T* grad, Mat* dX) const {
        Mat delta = dY;
        for (int l = layers() - 1; l >= 0; --l) {
            const Mat& in = c.a[size_t(l)];
            if (grad) {
                W(l, grad).noalias() += delta * in.transpose();
                b(l, grad) += delta.rowwise().sum();
            }
            if (l == 0 && !dX) break;
            Mat d_in = W(l).transpose() * delta;
            if (l == 0) {
                *dX = std::move(d_in);
                break;
            }
            // in = tanh(z): d tanh = 1 - tanh^2
            delta = (d_in.array() * (T(1) - in.array().square())).matrix();
        }
    }

private:
    void check_input(const Mat& X) const {
        if (X.rows() != inputs())
            throw std::invalid_argument("DenseNet: input has " + std::to_string(X.rows()) + " rows, the net takes " +
                                        std::to_string(inputs()));
    }
    std::vector<int> m_sizes;
    std::vector<size_t> m_offset;
    std::vector<T> m_params;
};

// Adam (Kingma & Ba 2015, arXiv:1412.6980) on a flat parameter vector.
template <typename T>
struct Adam {
    double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
    std::vector<double> m, v;
    long step = 0;
    void apply(std::vector<T>& params, const std::vector<T>& grad, double lr) {
        if (m.size() != params.size()) {
            m.assign(params.size(), 0.0);
            v.assign(params.size(), 0.0);
        }
        ++step;
        const double c1 = 1.0 - std::pow(beta1, double(step)), c2 = 1.0 - std::pow(beta2, double(step));
        for (size_t i = 0; i < params.size(); ++i) {
            const double g = double(grad[i]);
            m[i] = beta1 * m[i] + (1 - beta1) * g;
            v[i] = beta2 * v[i] + (1 - beta2) * g * g;
            params[i] = T(double(params[i]) - lr * (m[i] / c1) / (std::sqrt(v[i] / c2) + eps));
        }
    }
};

}  // namespace skinspace
