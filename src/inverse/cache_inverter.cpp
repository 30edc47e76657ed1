// Method cache: the RGB-cube cache's batch path (cache_batch.h), the same cache and code for
// CSV colours, images and the Python module.
#include "inverse/cache_batch.h"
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
        invert_with_cache(*table_inverse(), *m_tables.cache, m_setup.refine, rgb, n, out, kRefineAboveDe00, stats);
    }
};

}  // namespace

std::unique_ptr<Inverter> make_cache_inverter(const InverterSetup& setup, InverterTables tables) {
    return std::unique_ptr<Inverter>(new CacheInverter(setup, std::move(tables)));
}

}  // namespace skinspace
