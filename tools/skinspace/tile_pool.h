#pragma once
// Tiles of a batch (invert 'face.<UDIM>.exr' ...) run `in_flight` at a time, each on its own
// worker thread with `threads_per_tile` OpenMP threads, and are reported in input order on the
// calling thread, so the output (files and messages) is the same as a sequential run's.
//
// Errors: after a tile throws, no further tile starts; the tiles in flight finish; the tiles
// before the first failed one (in input order) are reported; then that tile's exception is
// rethrown. (A sequential run stops at the same tile; tiles after it that were already in flight
// may have been written.)
//
// Thread-safety: `job` runs on worker threads concurrently with other tiles' jobs (it must only
// share immutable or locked state: an Inverter is, inverse/inverter.h); `report` runs on the caller's thread.
#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <omp.h>

namespace skinspace::cli {

// Peak memory of one tile in flight, bytes: its strips (measured with 64-row strips: 1024^2
// +50 MB, 2048^2 +96 MB over the loaded table and cache, ~750 bytes a strip pixel: strip
// buffers, two sets of output planes, the EXR writer's compression buffers) and its mask.
constexpr double kTileBytesPerStripPixel = 768.0;
inline uint64_t tile_memory_estimate(int width, int height, int strip_rows, bool mask) {
    const double strip_px = double(width) * double(std::min(strip_rows, height));
    return uint64_t(strip_px * kTileBytesPerStripPixel + (mask ? 4.0 * double(width) * double(height) : 0.0));
}

// Share of the available memory the tiles in flight may take (the rest: other processes' growth).
constexpr double kTileMemoryShare = 0.5;

struct TileConcurrency {
    int in_flight = 1, threads_per_tile = 1;
    std::string why;  // for the progress line
};

// What `auto` picks (tile_concurrency): as many tiles as threads, one thread each. Measured with
// tools/bench/udim_batch_tool (4 tiles of 1024^2, method cache, 2-core share of a loaded machine,
// median of 3-5): default OpenMP settings 8.93 / 10.39 s in sequence against 5.45 / 5.35 s with 2
// in flight (the idle OpenMP threads of a 2-thread team spin between strips, taking the core the
// strip writer and the EXR threads need); OMP_WAIT_POLICY=passive 3.31 / 5.23 s against 2.33 /
// 5.20 s (the serial parts of one tile, read and write, overlap the other's inverse). Peak RSS
// 258 -> 304 MB (one more tile's strips).
constexpr const char* kAutoTilesHelp = "as many tiles as threads, one thread each";

// --parallel-tiles: "auto" -> 0, else a number in [1, 1024] (std::invalid_argument naming it).
inline int parse_parallel_tiles(const std::string& choice) {
    if (choice == "auto") return 0;
    size_t used = 0;
    long v = 0;
    try {
        v = std::stol(choice, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != choice.size() || v < 1 || v > 1024)
        throw std::invalid_argument("--parallel-tiles '" + choice +
                                    "' is not a number in [1, 1024] or auto; e.g. --parallel-tiles 2");
    return int(v);
}

// asked: parse_parallel_tiles' value (0 = auto); count: tiles; tile_bytes: the largest tile's
// tile_memory_estimate; available: available_memory_bytes() (0 = unknown: no memory cap);
// threads: OpenMP threads of the run.
inline TileConcurrency tile_concurrency(int asked, size_t count, uint64_t tile_bytes, uint64_t available, int threads) {
    TileConcurrency c;
    c.in_flight = int(std::min<size_t>(size_t(asked > 0 ? asked : std::max(1, threads)), std::max<size_t>(count, 1)));
    c.why = asked > 0 ? "--parallel-tiles " + std::to_string(asked) : "auto";
    if (available > 0 && tile_bytes > 0) {
        const double fit = kTileMemoryShare * double(available) / double(tile_bytes);
        if (fit < double(c.in_flight)) {
            c.in_flight = std::max(1, int(fit));
            c.why += ", capped by the available memory";
        }
    }
    c.threads_per_tile = std::max(1, threads / c.in_flight);
    return c;
}

template <class Result, class Job, class Report>
void run_tiles_in_order(size_t count, int in_flight, int threads_per_tile, Job job, Report report) {
    in_flight = int(std::max<size_t>(1, std::min<size_t>(size_t(std::max(1, in_flight)), count)));
    if (in_flight == 1) {  // the plain loop: no thread, the caller's OpenMP settings
        for (size_t t = 0; t < count; ++t) {
            Result r = job(t);
            report(t, r);
        }
        return;
    }
    std::mutex m;
    std::condition_variable done_cv;
    std::vector<std::optional<Result>> results(count);
    std::vector<std::exception_ptr> errors(count);
    std::vector<char> finished(count, 0);
    size_t next = 0;
    bool failed = false;
    auto worker = [&] {
        omp_set_num_threads(std::max(1, threads_per_tile));  // this thread's OpenMP teams
        for (;;) {
            size_t t;
            {
                std::lock_guard<std::mutex> lock(m);
                if (failed || next == count) return;
                t = next++;
            }
            std::optional<Result> r;
            std::exception_ptr e;
            try {
                r.emplace(job(t));
            } catch (...) {
                e = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(m);
            results[t] = std::move(r);
            errors[t] = e;
            finished[t] = 1;
            if (e) failed = true;
            done_cv.notify_all();
        }
    };
    std::vector<std::thread> workers;
    for (int i = 0; i < in_flight; ++i) workers.emplace_back(worker);
    std::exception_ptr first_error;
    for (size_t t = 0; t < count && !first_error; ++t) {
        std::unique_lock<std::mutex> lock(m);
        // A tile never started (after a failure) is never finished: stop waiting once all ran.
        done_cv.wait(lock, [&] { return finished[t] || (failed && next <= t); });
        if (!finished[t]) break;
        if (errors[t]) {
            first_error = errors[t];
            break;
        }
        Result r = std::move(*results[t]);
        results[t].reset();
        lock.unlock();
        try {
            report(t, r);
        } catch (...) {
            first_error = std::current_exception();
            std::lock_guard<std::mutex> relock(m);
            failed = true;
        }
    }
    for (auto& w : workers) w.join();
    if (!first_error)
        for (size_t t = 0; t < count && !first_error; ++t) first_error = errors[t];
    if (first_error) std::rethrow_exception(first_error);
}

}  // namespace skinspace::cli
