#pragma once
// Inverter: every inverse method (inverse_method.h) behind one interface, made by one factory.
// What the CSV path, the texture path, the demo, the Python module and the benches call.
//
// Input: n colours in the working space (linear Rec.709, D65; n x 3 floats, row-major).
// Output: one InverseResult each (parameters in natural units, occlusion in (0, 1], residual
// CIEDE2000 between o * colour(params) and the input through the table's forward map,
// in_gamut, uncertainties in natural units where the method gives them). Bad colours (NaN,
// Inf, zero, negative) never throw: they come out flagged (in_gamut 0), as InverseMap says.
//
// Methods:
//   flann  InverseMap::invert_batch: kNN + fit, each distinct colour once.
//   cache  the RGB-cube cache (cache_batch.h): trilinear lookup, the residual through the float
//          forward map, the fit only where the cell is untrusted (refine) or the lookup missed.
//          The cache is <table>.cache when usable for this inverse, else the full default cache
//          is built (64^3 every point, ~2 min on 2 loaded cores) and saved there for the default options.
//   mlp    the compact network's encoder (weights <table stem>_mlp.bin by default): no fit, no
//          uncertainties; refine = always starts the table inverse's fit from its output.
//
// Thread-safety: an Inverter is immutable after construction except for the cache method's
// memo of results (color_memo.h), which locks; invert() is const and runs OpenMP inside (call
// it from one thread at a time, or from several with OpenMP nesting off).
// Throws (factory): std::invalid_argument for bad options, std::runtime_error for files that
// cannot be read (the messages name the file and what to do).
#include <cstddef>
#include <memory>
#include <string>

#include "inverse/inverse_map.h"
#include "inverse/inverse_method.h"
#include "inverse/rgb_cache.h"

namespace skinspace {

struct InverterSetup {
    InverseMethod method = InverseMethod::flann;
    InverseOptions inverse;                        // the table inverse's options (flann, cache, mlp + fit)
    CacheRefine refine = CacheRefine::untrusted;   // cache: when to fit; mlp: always = fit from the encoder
    std::string table_path;                        // the table's file ("" = default): cache and weights sit beside it
    std::string mlp_path;                          // mlp weights ("" = mlp_path_for(table_path))
    bool progress = false;                         // notes and cache-build progress on stderr
};

// What a batch took (method cache; zero for the others), per pixel: colours, taken (the
// lookup as is), misses; and refined_distinct, the distinct colours fitted, and
// inverted_distinct, the distinct colours inverted at all (the rest came from the inverter's
// memo of earlier batches or repeated a colour of the batch; 0 when no memo was used).
struct InverterStats {
    size_t colors = 0, taken = 0, refined_distinct = 0, inverted_distinct = 0, misses = 0;
};

// The loaded pieces an inverter works on; a caller that keeps them (the Python Table, a batch
// of images, a test) shares them between inverters. `inverse` is made from forward +
// setup.inverse when null and the method needs it; `cache` (method cache) is loaded or built
// by the store's policy (cache_store.h) when null. Both must be of `forward`'s table.
struct InverterTables {
    std::shared_ptr<const ForwardMap> forward;     // required
    std::shared_ptr<const InverseMap> inverse;     // optional
    std::shared_ptr<const RgbCache> cache;         // optional
};

class Inverter {
public:
    virtual ~Inverter() = default;
    virtual InverseMethod method() const = 0;
    // Whether the uncertainty fields are filled (false: zeros).
    virtual bool has_uncertainty() const = 0;
    virtual void invert(const float* rgb, size_t n, InverseResult* out, InverterStats* stats = nullptr) const = 0;

    const ForwardMap& forward() const { return *m_tables.forward; }
    const std::shared_ptr<const ForwardMap>& forward_ptr() const { return m_tables.forward; }
    // The table inverse, or null when the method has none (mlp without the fit).
    const InverseMap* table_inverse() const { return m_tables.inverse.get(); }
    // The pieces it works on (to share with another inverter).
    const InverterTables& tables() const { return m_tables; }
    const InverterSetup& setup() const { return m_setup; }

protected:
    Inverter(const InverterSetup& setup, InverterTables tables) : m_setup(setup), m_tables(std::move(tables)) {}
    InverterSetup m_setup;
    InverterTables m_tables;
};

std::unique_ptr<Inverter> make_inverter(const InverterSetup& setup, InverterTables tables);
// Loads the table at setup.table_path ("" = the default table) and makes the inverter.
std::unique_ptr<Inverter> make_inverter(const InverterSetup& setup);

// The registered makers (one per X(name) of inverse_method.h), each in <name>_inverter.cpp.
// `tables.inverse` is non-null on entry when the method needs the table inverse.
#define SKINSPACE_DECLARE_MAKER(name) \
    std::unique_ptr<Inverter> make_##name##_inverter(const InverterSetup& setup, InverterTables tables);
SKINSPACE_INVERSE_METHODS(SKINSPACE_DECLARE_MAKER)
#undef SKINSPACE_DECLARE_MAKER

}  // namespace skinspace
