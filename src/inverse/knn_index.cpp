#include "inverse/knn_index.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include <flann/flann.hpp>

namespace skinspace {

struct KnnIndex::Impl {
    flann::Matrix<float> data;
    flann::KDTreeSingleIndex<flann::L2_Simple<float>> tree;
    Impl(float* p, size_t n)
        // Leaf size 10: FLANN's default; exactness does not depend on it, only speed.
        : data(p, n, 3), tree(data, flann::KDTreeSingleIndexParams(10)) {
        tree.buildIndex();
    }
};

KnnIndex::KnnIndex(std::vector<float> points) : m_points(std::move(points)) {
    if (m_points.empty() || m_points.size() % 3 != 0)
        throw std::invalid_argument("KnnIndex: need n x 3 points, got " + std::to_string(m_points.size()) +
                                    " floats");
    m_impl = std::make_unique<Impl>(m_points.data(), size());
}

KnnIndex::~KnnIndex() = default;

size_t KnnIndex::knn(const float* query, size_t k, size_t* out_index, float* out_dist_sqr) const {
    if (k < 1) throw std::invalid_argument("KnnIndex::knn: k must be >= 1");
    k = std::min(k, size());
    flann::KNNSimpleResultSet<float> result(k);
    // checks = FLANN_CHECKS_UNLIMITED, eps = 0: exact search.
    flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0.0f, true);
    m_impl->tree.findNeighbors(result, query, params);
    result.copy(out_index, out_dist_sqr, k, true);
    return k;
}

size_t knn_brute_force(const std::vector<float>& points, const float* q, size_t k, size_t* out_index,
                       float* out_dist_sqr) {
    size_t n = points.size() / 3;
    k = std::min(k, n);
    std::vector<std::pair<float, size_t>> d(n);
    for (size_t i = 0; i < n; ++i) {
        float dx = points[3 * i] - q[0], dy = points[3 * i + 1] - q[1], dz = points[3 * i + 2] - q[2];
        d[i] = {dx * dx + dy * dy + dz * dz, i};
    }
    std::partial_sort(d.begin(), d.begin() + long(k), d.end());
    for (size_t i = 0; i < k; ++i) {
        out_index[i] = d[i].second;
        out_dist_sqr[i] = d[i].first;
    }
    return k;
}

}  // namespace skinspace
