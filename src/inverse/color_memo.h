#pragma once
// The results of one inverter's lifetime, by colour. A texture is inverted a strip at a time,
// and a face repeats its colours across strips: the shared 27 Mpx capture has 81,289 distinct
// 8-bit colours under its mask (985,904 summed over 64-row strips) for 19.3 M pixels. With the
// memo each distinct colour is inverted once, and every other pixel is a hash lookup.
//
// What a colour's result is does not change: the cache inverse of a colour depends on its float
// bits only (lookup, residual, fit from the interpolated start). A colour's first strip
// fixes it, and strips are inverted in image order, so outputs do not depend on the thread count.
//
// Bounded: at most `max_entries` colours (~170 bytes each, table included); once full, new
// colours are inverted and not kept (no eviction). A memo that does not pay (under half of the
// pixels of its first kProbeLookups reused an inversion: float images, where nearly every
// pixel is a colour of its own) switches itself off; it keeps what it holds (so that another
// thread's lookups stay valid) and takes no more.
//
// Open addressing with linear probing over a power-of-two table, load factor <= 1/2.
// Thread-safety: find_batch and gather_batch take a shared lock, insert_batch and account an
// exclusive one, so concurrent batches (parallel tiles, Python threads) may share one memo.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <shared_mutex>
#include <vector>

#include "core/color_key.h"
#include "inverse/inverse_map.h"

namespace skinspace {

class ColorMemo {
public:
    static constexpr uint32_t kNone = 0xFFFFFFFFu;
    // 2^18 colours (~45 MB when full): 3x the distinct colours of the shared 8-bit capture.
    static constexpr size_t kDefaultMaxEntries = size_t(1) << 18;
    static constexpr size_t kProbeLookups = size_t(1) << 20;

    explicit ColorMemo(size_t max_entries = kDefaultMaxEntries);

    bool enabled() const { return m_enabled.load(std::memory_order_relaxed); }

    // slot[i] = the entry of colour rgb[3i..3i+2], or kNone. Parallel inside (OpenMP).
    void find_batch(const float* rgb, size_t n, uint32_t* slot) const;
    // For every i with slot[i] != kNone: out[i] and outcome[i] from the entry.
    void gather_batch(const uint32_t* slot, size_t n, InverseResult* out, uint8_t* outcome) const;
    // Keeps the n colours rgb[3j..3j+2] with results res[j] and outcomes outcome[j] while there
    // is room. A colour already present keeps its entry.
    void insert_batch(const float* rgb, size_t n, const InverseResult* res, const uint8_t* outcome);
    // Records a batch of `pixels` of which `reused` needed no inversion of their own (found in
    // the memo, or a repeat within the batch); switches the memo off when the probe shows it
    // does not pay.
    void account(size_t pixels, size_t reused);

    size_t size() const;

private:
    uint32_t probe(const ColorKey& k, size_t& at) const;  // entry or kNone; `at` = its table position
    void grow();

    size_t m_max;
    std::atomic<bool> m_enabled{true};
    size_t m_pixels = 0, m_reused = 0;  // the probe's counts (under the exclusive lock)
    mutable std::shared_mutex m_mutex;
    std::vector<ColorKey> m_keys;     // table of 2^k positions
    std::vector<uint32_t> m_entry;    // per position: index into m_results, or kNone
    std::vector<InverseResult> m_results;
    std::vector<uint8_t> m_outcomes;
};

}  // namespace skinspace
