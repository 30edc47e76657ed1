#pragma once
// KnnIndex: exact k-nearest-neighbour search over 3-D colour features (FLANN
// KDTreeSingleIndex, i.e. one k-d tree searched exhaustively - checks = unlimited, eps = 0 - so
// the result equals brute force; tests/inverse/inverse_map_test.cpp KnnIndex.EqualsBruteForce compares them).
//
// Distances are squared Euclidean in the feature space (out_dist_sqr), float precision.
//
// Threading guarantees: building is not thread-safe (constructor only); after construction
// every query is const, allocates its own result set and touches no shared mutable state, so
// any number of threads may query one index at once. (FLANN's own multi-threaded knnSearch
// over a query matrix is not used: the callers parallelise over colours with OpenMP.)
// Throws std::invalid_argument for an empty point set or k < 1.
#include <cstddef>
#include <memory>
#include <vector>

namespace skinspace {

class KnnIndex {
public:
    // points: n x 3 floats, row-major (copied).
    explicit KnnIndex(std::vector<float> points);
    ~KnnIndex();
    KnnIndex(const KnnIndex&) = delete;
    KnnIndex& operator=(const KnnIndex&) = delete;

    size_t size() const { return m_points.size() / 3; }
    const float* point(size_t i) const { return &m_points[3 * i]; }
    // The min(k, size()) nearest points to query (3 floats), nearest first. Returns the count.
    size_t knn(const float* query, size_t k, size_t* out_index, float* out_dist_sqr) const;

private:
    struct Impl;
    std::vector<float> m_points;
    std::unique_ptr<Impl> m_impl;
};

// Brute-force oracle of knn() (O(n) per query), for tests.
size_t knn_brute_force(const std::vector<float>& points, const float* query, size_t k,
                       size_t* out_index, float* out_dist_sqr);

}  // namespace skinspace
