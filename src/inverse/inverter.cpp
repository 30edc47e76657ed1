#include "inverse/inverter.h"

#include <stdexcept>

#include "inverse/maps_csv.h"

namespace skinspace {

std::unique_ptr<Inverter> make_inverter(const InverterSetup& setup, InverterTables tables) {
    if (!tables.forward) throw std::invalid_argument("make_inverter: no forward map");
    // Every method but the bare encoder works through the table inverse.
    const bool needs_inverse = !(setup.method == InverseMethod::mlp && setup.refine != CacheRefine::always);
    if (needs_inverse && !tables.inverse) tables.inverse = std::make_shared<const InverseMap>(tables.forward, setup.inverse);
    switch (setup.method) {
#define SKINSPACE_MAKE_CASE(name) \
    case InverseMethod::name: return make_##name##_inverter(setup, std::move(tables));
        SKINSPACE_INVERSE_METHODS(SKINSPACE_MAKE_CASE)
#undef SKINSPACE_MAKE_CASE
    }
    throw std::invalid_argument("make_inverter: unknown inverse method");
}

std::unique_ptr<Inverter> make_inverter(const InverterSetup& setup) {
    InverterTables tables;
    tables.forward = std::make_shared<const ForwardMap>(load_map_table(setup.table_path));
    return make_inverter(setup, std::move(tables));
}

}  // namespace skinspace
