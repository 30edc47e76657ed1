#pragma once
// Splits `walks` into batches of kWalksPerBatch (the last one shorter) and runs
// body(batch_index, first_walk, walk_count) for each, on the OpenMP threads
// (omp_get_max_threads(); set with omp_set_num_threads or OMP_NUM_THREADS), with dynamic
// hand-out. The body must write only its own batch's slot; callers then combine slots in batch
// order, which is what makes results independent of the thread count.
// The body must not throw (an exception cannot cross an OpenMP region): validate first.
#include <cstdint>

#include "mc/medium.h"

namespace skinspace::mc {

inline uint64_t batch_count(uint64_t walks) {
    return (walks + kWalksPerBatch - 1) / kWalksPerBatch;
}

template <class Body>
void for_each_batch(uint64_t walks, Body&& body) {
    const auto n_batches = static_cast<int64_t>(batch_count(walks));
#pragma omp parallel for schedule(dynamic, 1)
    for (int64_t b = 0; b < n_batches; ++b) {
        const uint64_t first = static_cast<uint64_t>(b) * kWalksPerBatch;
        const uint64_t count = walks - first < kWalksPerBatch ? walks - first : kWalksPerBatch;
        body(static_cast<uint64_t>(b), first, count);
    }
}

}  // namespace skinspace::mc
