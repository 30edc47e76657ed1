#include "inverse/color_memo.h"

#include <mutex>

namespace skinspace {

ColorMemo::ColorMemo(size_t max_entries) : m_max(max_entries) {}

uint32_t ColorMemo::probe(const ColorKey& k, size_t& at) const {
    const size_t mask = m_keys.size() - 1;
    for (at = ColorKeyHash{}(k) & mask;; at = (at + 1) & mask) {
        const uint32_t e = m_entry[at];
        if (e == kNone || m_keys[at] == k) return e;
    }
}

void ColorMemo::find_batch(const float* rgb, size_t n, uint32_t* slot) const {
    std::shared_lock<std::shared_mutex> lock(m_mutex);
    if (m_results.empty() || !enabled()) {
        for (size_t i = 0; i < n; ++i) slot[i] = kNone;
        return;
    }
#pragma omp parallel for schedule(static, 4096)
    for (long ii = 0; ii < long(n); ++ii) {
        size_t at;
        slot[ii] = probe(ColorKey::of(rgb + 3 * size_t(ii)), at);
    }
}

void ColorMemo::grow() {
    const size_t cap = m_keys.empty() ? size_t(1) << 12 : 2 * m_keys.size();
    std::vector<ColorKey> old_keys(cap);
    std::vector<uint32_t> old_entry(cap, kNone);
    old_keys.swap(m_keys);
    old_entry.swap(m_entry);
    for (size_t p = 0; p < old_entry.size(); ++p) {
        if (old_entry[p] == kNone) continue;
        size_t at;
        probe(old_keys[p], at);
        m_keys[at] = old_keys[p];
        m_entry[at] = old_entry[p];
    }
}

void ColorMemo::gather_batch(const uint32_t* slot, size_t n, InverseResult* out, uint8_t* outcome) const {
    std::shared_lock<std::shared_mutex> lock(m_mutex);
#pragma omp parallel for schedule(static, 4096)
    for (long ii = 0; ii < long(n); ++ii) {
        const uint32_t e = slot[ii];
        if (e == kNone) continue;
        out[ii] = m_results[e];
        outcome[ii] = m_outcomes[e];
    }
}

void ColorMemo::insert_batch(const float* rgb, size_t n, const InverseResult* res, const uint8_t* outcome) {
    std::unique_lock<std::shared_mutex> lock(m_mutex);
    for (size_t j = 0; j < n; ++j) {
        if (!enabled() || m_results.size() >= m_max) return;
        if (2 * (m_results.size() + 1) > m_keys.size()) grow();
        const ColorKey k = ColorKey::of(rgb + 3 * j);
        size_t at;
        if (probe(k, at) != kNone) continue;
        m_keys[at] = k;
        m_entry[at] = uint32_t(m_results.size());
        m_results.push_back(res[j]);
        m_outcomes.push_back(outcome[j]);
    }
}

void ColorMemo::account(size_t pixels, size_t reused) {
    std::unique_lock<std::shared_mutex> lock(m_mutex);
    if (!enabled() || m_pixels >= kProbeLookups) return;
    m_pixels += pixels;
    m_reused += reused;
    if (m_pixels >= kProbeLookups && 2 * m_reused < m_pixels) m_enabled.store(false, std::memory_order_relaxed);
}

size_t ColorMemo::size() const {
    std::shared_lock<std::shared_mutex> lock(m_mutex);
    return m_results.size();
}

}  // namespace skinspace
