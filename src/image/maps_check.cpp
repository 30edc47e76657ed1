#include "image/maps_check.h"

#include <stdexcept>

#include "core/checksum.h"
#include "image/map_layers.h"
#include "inverse/rgb_cache.h"

namespace skinspace {

std::string check_maps_table(const LayeredExrReader& maps, const SkinTable& table, const std::string& table_path,
                             bool force) {
    const std::string id = maps.attribute(kAttrTableId), made_with = maps.attribute(kAttrTable);
    const std::string ours = hex64(table_identity(table));
    if (id.empty())
        return "'" + maps.path() + "' records no table id (" + kAttrTableId + "); assuming it was made with '" +
               table_path + "' (id " + ours + ")";
    if (id == ours) return "";
    const std::string what = "'" + maps.path() + "' was made with table id " + id +
                             (made_with.empty() ? std::string() : " ('" + made_with + "')") + " but '" + table_path +
                             "' has id " + ours;
    if (force) return what + "; used anyway (--force-table)";
    throw std::runtime_error(what + "; give --table with the table that made it" +
                             (made_with.empty() ? std::string() : " (" + made_with + ")") +
                             ", or --force-table to use this one");
}

MapPixelCheck::MapPixelCheck(const SkinTable& table) {
    for (int d = 0; d < kParamCount; ++d) {
        const Axis& a = table.grid.axes[size_t(d)];
        const double slack = 1e-3 * (a.max - a.min);
        m_lo[d] = float(a.min - slack);
        m_hi[d] = float(a.max + slack);
    }
}

bool MapPixelCheck::params_valid(const float p[kParamCount]) const {
    for (int d = 0; d < kParamCount; ++d)
        if (!(p[d] >= m_lo[d] && p[d] <= m_hi[d])) return false;  // NaN fails both
    return true;
}

std::string MapsValidity::warning(const std::string& path, const std::string& what_was_done) const {
    if (bad_params == 0 && bad_occlusion == 0) return "";
    return std::to_string(bad_params + bad_occlusion) + " of " + std::to_string(pixels) + " pixels of '" + path +
           "' have non-finite or out-of-range params (" + std::to_string(bad_params) + ") or occlusion (" +
           std::to_string(bad_occlusion) + "): " + what_was_done;
}

}  // namespace skinspace
