#include "table/table_identity.h"

#include "core/checksum.h"

namespace skinspace {

uint64_t table_identity(const SkinTable& t) {
    uint64_t h = fnv1a64(&t.provenance.seed, sizeof t.provenance.seed);
    h = fnv1a64(t.provenance.created_utc, h);
    for (const Axis& a : t.grid.axes) {
        h = fnv1a64(a.name, h);
        int w = int(a.warp);
        h = fnv1a64(&w, sizeof w, h);
        h = fnv1a64(&a.min, sizeof a.min, h);
        h = fnv1a64(&a.max, sizeof a.max, h);
        h = fnv1a64(&a.nodes, sizeof a.nodes, h);
    }
    h = fnv1a64(t.wavelengths_nm.data(), t.wavelengths_nm.size() * sizeof(double), h);
    return fnv1a64(t.xyz.data(), t.xyz.size() * sizeof(float), h);
}

}  // namespace skinspace
