// Method cache: the RGB-cube cache's batch path (cache_batch.h), the same cache and code for
// CSV colours, images and the Python module. The inverter keeps a memo of its results by
// colour (color_memo.h), so a colour repeated across strips or tiles is inverted once.
#include <unordered_map>
#include <vector>

#include "core/color_key.h"
#include "inverse/cache_batch.h"
#include "inverse/color_memo.h"
#include "inverse/cache_store.h"
#include "inverse/inverter.h"

namespace skinspace {

namespace {

class CacheInverter final : public Inverter {
public:
    CacheInverter(const InverterSetup& setup, InverterTables tables)
        : Inverter(setup, std::move(tables)) {
        if (!m_tables.cache)
            m_tables.cache = std::make_shared<const RgbCache>(
                load_or_build_full_cache(*table_inverse(), setup.table_path, setup.progress));
    }
    InverseMethod method() const override { return InverseMethod::cache; }
    bool has_uncertainty() const override { return true; }
    void invert(const float* rgb, size_t n, InverseResult* out, InverterStats* stats) const override {
        if (n == 0 || !m_memo.enabled()) {
            invert_with_cache(*table_inverse(), *m_tables.cache, m_setup.refine, rgb, n, out, kRefineAboveDe00, stats);
            return;
        }
        // Colours the memo holds are gathered; each distinct other colour is inverted once.
        std::vector<uint32_t> slot(n);
        m_memo.find_batch(rgb, n, slot.data());
        std::vector<uint32_t> local(n, ColorMemo::kNone);  // a missing pixel's distinct colour
        std::vector<float> todo;                          // the distinct missing colours
        {
            std::unordered_map<ColorKey, uint32_t, ColorKeyHash> seen;
            for (size_t i = 0; i < n; ++i) {
                if (slot[i] != ColorMemo::kNone) continue;
                const auto [it, inserted] = seen.emplace(ColorKey::of(rgb + 3 * i), uint32_t(todo.size() / 3));
                if (inserted) todo.insert(todo.end(), rgb + 3 * i, rgb + 3 * i + 3);
                local[i] = it->second;
            }
        }
        const size_t m = todo.size() / 3;
        std::vector<InverseResult> res(m);
        std::vector<uint8_t> res_outcome(m);
        InverterStats inner;
        invert_with_cache(*table_inverse(), *m_tables.cache, m_setup.refine, todo.data(), m, res.data(), kRefineAboveDe00,
                          &inner, res_outcome.data());
        m_memo.insert_batch(todo.data(), m, res.data(), res_outcome.data());
        m_memo.account(n, n - m);
        std::vector<uint8_t> outcome(n);
        m_memo.gather_batch(slot.data(), n, out, outcome.data());
        size_t taken = 0, missed = 0;
#pragma omp parallel for schedule(static, 4096) reduction(+ : taken, missed)
        for (long ii = 0; ii < long(n); ++ii) {
            const size_t i = size_t(ii);
            if (local[i] != ColorMemo::kNone) {
                out[i] = res[local[i]];
                outcome[i] = res_outcome[local[i]];
            }
            taken += outcome[i] == kCacheOutcomeTaken;
            missed += outcome[i] == kCacheOutcomeMissed;
        }
        if (stats) {
            stats->colors += n;
            stats->taken += taken;
            stats->misses += missed;
            stats->refined_distinct += inner.refined_distinct;
            stats->inverted_distinct += m;
        }
    }

private:
    // Every batch's results by colour (strips, tiles, Python calls): a colour is inverted once.
    mutable ColorMemo m_memo;
};

}  // namespace

std::unique_ptr<Inverter> make_cache_inverter(const InverterSetup& setup, InverterTables tables) {
    return std::unique_ptr<Inverter>(new CacheInverter(setup, std::move(tables)));
}

}  // namespace skinspace
