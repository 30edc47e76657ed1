#pragma once
// RgbCache: the inverse map precomputed on a dense lattice over the skin gamut, read back by
// trilinear interpolation (issue 4, item 4: the fast path of `skinspace invert --method cache`).
//
// Lattice. Axes (w, c1, c2) of log linear sRGB: w = (ln r + ln g + ln b) / 3 (log luminance,
// skin spans decades in it), c1 = ln r - ln g, c2 = ln g - ln b (chromaticity). Occlusion
// rgb = o * albedo is then a pure shift along w, so the lattice covers the table's chromaticity
// box once and stretches down in w by ln(min_occlusion); a box in log RGB would be mostly empty
// off the grey diagonal. Each axis has `resolution` points; its range is the table's node range
// plus kPadCells lattice cells each side.
//
// Points. Every lattice point is solved (InverseMap::invert, the FLANN + Levenberg-Marquardt
// path, with its options; issue 13): those near the table's gamut (chromaticity cell within
// kPadCells of a table colour, w within kPadCells of that chromaticity's w range) first, the
// others get their projection, the nearest colour the model makes (refine.h closure stage), so
// no colour inside the lattice needs a fit from scratch. Each kNN start picks its basin of the
// fit on its own, so `continuation_passes` passes then re-fit every point from its own and its
// 6 neighbours' solutions and keep the lowest cost (Jacobi, independent of the thread count).
// Those are the prior's choices, point by point; where a cell's corners hold different members
// of the colour's family of exact solutions, `consistency_passes` passes move its corners to
// the exact solution nearest the midpoint of the point's own fit and its neighbours' mean
// (kConsistencyPull; nearest_fit, kConsistencyWeight), keeping each move only if it matches
// the colour within kConsistencySlackDe00 of the point's own fit (Jacobi too); corners of
// trusted cells only stay as they are. continuity_tool, full ranges p99 3.52 -> 3.03 %.
// Per point: the warped parameters u (grid.h), ln o, a valid flag, the fit's residual dE00 and
// the six InverseResult uncertainties (float).
//
// Cell check. A cell is "trusted" when its 8 corners are solved and the interpolated parameters
// at its centre reproduce the centre's colour within 0.05 dE00 of the best match there: of the
// colour itself where the corners' fits are in gamut, else of the centre's own fit (its
// projection) from the interpolated start. Where
// the solution jumps between basins across a cell (melanin vs occlusion and thickness trade
// off), or bends sharply, interpolated parameters give a poor colour; those cells fail the check.
//
// Lookup. The 8 corners of the cell holding the colour are interpolated in (u, ln o). Corners
// that are unsolved are dropped and the weights renormalised (the result is then flagged
// `edge`); a colour outside the lattice, non-finite, with a channel <= 0 (or < 1e-30, > 1e30),
// or in a cell with no solved corner is a miss. Refinement (CacheRefine) moves the interpolated
// solution onto the exact family by the shortest step (InverseMap::invert_near, refine.h
// nearest_fit; Tikhonov weight kNearWeight around the start: the lookup, over the corners in
// the heaviest corner's family only, family_start): never, only in untrusted cells
// (the CLI's default), or always. The lookup is continuous in the colour, and so is the start
// and the step from it except where the heaviest corner changes family (there the start
// switches: a jump on that surface in place of scatter over the cell); the prior's own fit
// (invert_from) would pick the family's most probable member afresh, which jumps between
// neighbouring colours. continuity_tool, full ranges p99 of the largest axis change: prior's
// refit 17.4 %, nearest fit 3.52, + consistency passes 3.03, + family start 2.61 (max 62.9 at
// a switch). The lattice points are the prior's fits where their cells are trusted, moved by
// the consistency passes elsewhere. Measured closure of each mode: the issue 4 closing note,
// tools/bench/cache_closure_tool, continuity_tool, tests/inverse/rgb_cache_test.cpp.
//
// File (`<table>.cache` by default, cache_path_for()): little-endian binary, magic "SKRGBCCH",
// format version, sizes of the stored types, the lattice, the identity of the table it was
// built from (table_identity(): FNV-1a over the grid, wavelengths and node colours) and its
// created_utc, the identity of the inverse that solved it (InverseMap::identity(): algorithm
// version and options), min_occlusion and in_gamut_de00, the data, then an FNV-1a 64 checksum
// of all preceding bytes.
// Written atomically. load() refuses a wrong magic / version / size, a checksum mismatch and a
// cache built from another table, each with a message naming the file and what to do. A
// well-formed file is read straight into the lattice arrays and checksummed on the way (one
// copy in memory: lut/default.h5.cache is 15.7 MB); any other goes through one buffer, checked
// in the format's order, so that every problem is named as before.
//
// Thread-safety: immutable after build / load; lookups and invert() are const and safe from any
// number of threads. The batch calls run OpenMP over the colours. build() runs OpenMP.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "inverse/inverse_map.h"
#include "table/table_identity.h"

namespace skinspace {

class BinaryReader;  // core/binary_io.h

// 2: records the inverse identity; 3: lattices with the consistency passes (same layout: a
// version-2 file is refused, so that a cache built before them is rebuilt, not kept).
constexpr int kRgbCacheFormatVersion = 3;

// Above this residual (dE00) a lookup in an untrusted cell is refined by the fit (the batch
// path, cache_batch.h), and a refined fit is retried from the nearest solved corner and then by
// the full FLANN path: a third of the issue 4 p99 target, well above the median fit residual
// (~0.003 on the test table). The one owner of the threshold.
constexpr double kRefineAboveDe00 = 0.1;
// Tikhonov weight of the refit of a lookup (refine.h nearest_fit), dE^2 per span^2 (the
// prior's per-axis weight, centred on the refit's start instead of the typical skin): the refit
// moves the start (family_start) onto the exact family by a short step, so it stays nearly as
// continuous as the start (issue 13). Chosen on continuity_tool --seed-offset 1000 (tuning
// colours, not the reported ones), full ranges p99 of the largest axis change: 0.03 -> 5.2 %,
// 0.1 -> 3.7, 0.3 -> 3.5, 1 -> 3.2, with closure p99 0.093 up to 0.096 at 1 (refits then end
// above kRefineAboveDe00 more often and take the retries, which jump); measured before the
// consistency passes and the family start, not re-tuned since.
constexpr double kNearWeight = 0.3;
// Consistency passes (RgbCache::consistency): the start of a free point's refit is
// (1 - pull) x its own prior fit + pull x the mean of its neighbours (0.5: equal weight, the
// stated rule; continuity_tool --seed-offset 1000, full ranges p99: pull 0 -> 3.51 %, 0.5 ->
// 2.78, 0.65 -> 2.66, 0.8 -> 2.43, 1 -> 1.30, while the measured skin read through the cache
// drifts from the prior's choice: Vrhel dE00 under A 0.329 -> 0.386, 0.413, 0.471, 0.633, every
// colour of an untrusted cell refined; shipped, through the CLI's path: 0.378).
constexpr double kConsistencyPull = 0.5;
// Tikhonov weight of that refit (nearest_fit, dE^2 per span^2): lower than kNearWeight, so the
// lattice points close (tuning seeds, un-anchored pull 1: 0.3 and 10 passes p99 3.45 %, 0.03 and
// 5 passes 1.94 %).
constexpr double kConsistencyWeight = 0.03;
// A move is kept if its fit's residual is within this of the point's prior fit (dE00).
constexpr double kConsistencySlackDe00 = 0.01;

// Family of the refit's start (family_start): corners further than this from the heaviest corner
// on some axis (span units: warped parameter spans, ln o per unit) hold another member of the
// colour's family of exact solutions (the lattice's two families: o ~ 0.07 with little melanin
// against o ~ 0.6-1 with more) and are left out of the start. Chosen on continuity_tool
// --seed-offset 1000, full ranges p99 / max: off 2.79 / 7.0 %, 0.1 2.33 / 40, 0.3 2.15 / 37,
// 0.6 2.05 / 5.9, 0.75 1.97 / 5.9, 0.9 1.97 / 5.9, 1 2.17 / 5.9: the middle of the plateau.
constexpr double kFamilySpan = 0.75;

// The start of a lookup's refit in its cell (RgbCache::invert): the trilinear blend, over the
// solved corners within kFamilySpan of the heaviest solved corner on every axis (|x_c - x_h| /
// span), of their fit vectors, the weights renormalised. Where the corners hold one family
// this is the lookup itself; where they hold two, a blend across both is far from either (the
// worst continuity pair before: trilinear residual 2.2 dE00, refits from two colours 1e-3
// apart 30 um apart in thickness), and a refit from it lands anywhere. The start then
// switches family where the heaviest corner does: a jump there, in place of scatter over the
// whole cell. valid[c]: corner c solved; w: the trilinear weights; false when none is solved.
bool family_start(const FitVector corners[8], const bool valid[8], const float w[8], const FitVector& span,
                  FitVector& start);

// "<table_path>.cache"
std::string cache_path_for(const std::string& table_path);

struct RgbCacheOptions {
    int resolution = 64;           // lattice points per axis, 4..512
    double min_occlusion = 0.2;    // the lattice reaches down to w_min + ln(min_occlusion)
    int continuation_passes = 2;   // re-fits of each point from its neighbours' solutions
    int consistency_passes = 10;   // moves of untrusted cells' corners towards their neighbours (header)
    bool progress = false;         // progress lines on stderr
};

// When RgbCache::invert runs the fit from the interpolated start: never (lookup only), in
// cells not trusted by the build's centre check only, or always.
enum class CacheRefine { never, untrusted, always };
// "never" | "untrusted" | "always"; throws std::invalid_argument naming `what` (the option or
// argument it came from: "--refine" on the command line), the value and the choices.
CacheRefine parse_cache_refine(const std::string& name, const std::string& what = "refine");

// One fast lookup: natural parameters, occlusion and flags.
struct CacheSample {
    float params[kParamCount];  // natural units, axis order of grid.h
    float occlusion;
    uint8_t flags;              // kCacheHit | kCacheEdge | kCacheTrusted
};
constexpr uint8_t kCacheHit = 1;      // the colour is inside the lattice with >= 1 solved corner
constexpr uint8_t kCacheEdge = 2;     // some corners were unsolved (renormalised)
// The cell passed the build's check: 8 solved corners, and the interpolated parameters at the
// cell's centre reproduce its colour within 0.05 dE00 of the best match (the colour itself in
// gamut, its projection off the gamut): the lookup alone is trusted (no refinement needed).
constexpr uint8_t kCacheTrusted = 4;

class RgbCache {
public:
    // Solves the lattice with `inverse` (OpenMP). Throws std::invalid_argument for a bad
    // resolution (< 4 or > 512) or min_occlusion outside (0, 1].
    static RgbCache build(const InverseMap& inverse, const RgbCacheOptions& options = {});
    // Throws std::runtime_error naming the path: unreadable, not a cache, version / size
    // mismatch, checksum mismatch, built from another table than `table`, or (with `inverse`)
    // solved by another inverse algorithm or options (rebuild with `skinspace build-cache`).
    static RgbCache load(const std::string& path, const SkinTable& table, const InverseMap* inverse = nullptr);
    void save(const std::string& path) const;  // atomic

    int resolution() const { return m_n; }
    uint64_t table_id() const { return m_table_id; }
    uint64_t inverse_id() const { return m_inverse_id; }
    size_t points() const { return m_x.size() / Slot::stride; }
    size_t solved_points() const;
    double in_gamut_de00() const { return m_in_gamut_de00; }

    // Lattice geometry: axis k (0 = w, 1 = c1, 2 = c2; see above) starts at lattice_min(k) and
    // steps by lattice_step(k), resolution() points.
    double lattice_min(int axis) const { return m_min[axis]; }
    double lattice_step(int axis) const { return m_step[axis]; }
    // The top of the gamut per chromaticity (gamut_ceiling.h): for each (c1, c2) column of the
    // lattice (index i1 * resolution() + i2), the highest w at which a colour is explained within
    // `in_gamut_de00` by the stored fits, interpolated between the last point inside and the
    // first point above; NaN where no point of the column is inside (rgb_cache_ceiling.cpp).
    std::vector<float> column_ceilings_w(double in_gamut_de00) const;

    // Interpolated fit vector (u, ln o) of a linear sRGB colour; false on a miss. `edge`, if
    // given, is set when some corners were unsolved.
    bool lookup(const float rgb[3], FitVector& x, bool* edge = nullptr) const;
    // Interpolated uncertainties (the five parameters, then occlusion; as InverseResult) over
    // the solved corners of the colour's cell; false on a miss (out left untouched).
    bool lookup_uncertainty(const float rgb[3], float out[kFitDims]) const;
    // The fast path: rgb n x 3 linear sRGB (row-major) -> n samples. A miss gives params = NaN,
    // occlusion = NaN, flags = 0. No residual is computed (kCacheTrusted says whether the cell
    // passed the build's check). OpenMP over blocks of 256 colours.
    // With `uncertainty` (n x kFitDims floats), also the interpolated uncertainties of each
    // hit (as lookup_uncertainty; NaN on a miss).
    void lookup_batch(const float* rgb, size_t n, CacheSample* out, float* uncertainty = nullptr) const;

    // A full InverseResult: interpolated lookup, optional refinement (inverse.invert_near from
    // family_start),
    // true residual through the forward map, uncertainties interpolated from the lattice.
    // A valid colour (finite, every channel > 0) outside the lattice is off the gamut (the
    // lattice holds every colour the model makes, padded), or darker than o_min times it, where
    // CIEDE2000 hardly tells it from black: its start is the solution at the nearest lattice
    // point (lattice coordinates clamped to the box, trilinear there), and its projection is
    // the fit from that start (the nearest model colour in CIELAB, refine.h's closure stage)
    // or the start itself when its CIEDE2000 residual is lower; `never` takes the start. One
    // fit instead of the FLANN path's two (a capture's background: 4 M pixels, 170 k distinct
    // colours). An invalid colour falls back to inverse.invert
    // (FLANN) when `fallback`, else gives the prior centre, o = 1, residual kInvalidResidual,
    // in_gamut 0. `inverse` must be on the cache's table.
    // With refinement, a fit that ends above kRefineAboveDe00 is retried from the nearest solved
    // corner's solution (invert_near from there) and then (with `fallback`) by inverse.invert;
    // the best match is kept.
    // Not where every corner's fit is out of gamut: the colour is off the gamut and the fit from
    // the interpolated start is its projection.
    InverseResult invert(const InverseMap& inverse, const Eigen::Vector3d& rgb, CacheRefine refine,
                         bool fallback = true) const;
    void invert_batch(const InverseMap& inverse, const float* rgb, size_t n, InverseResult* out,
                      CacheRefine refine, bool fallback = true) const;

private:
    // The floats of one lattice point in m_x: the fit vector (u[5] warped, ln o), the trusted
    // flag of the cell whose lower corner it is, and valid (1 solved / 0 unsolved).
    struct Slot {
        enum : int { u = 0, ln_o = kParamCount, trusted = kFitDims, valid = kFitDims + 1, stride };
    };
    // The floats of one point in m_aux: the six InverseResult uncertainties (the parameters,
    // then occlusion; natural units), then the fit's residual dE00.
    struct AuxSlot {
        enum : int { uncertainty = 0, residual = kFitDims, stride };
    };
    // Trilinear sum over the 8 corners of the colour's cell: acc[0..7] = sum w_c x_c (acc[7] =
    // the weight of the solved corners), w = the corner weights, base = the lower corner.
    // False when the colour is outside the lattice or invalid; with `clamp`, a valid colour
    // outside is read at the nearest point of the lattice box (false only when invalid or no
    // corner there is solved).
    bool interpolate(const float rgb[3], float acc[Slot::stride], float w[8], size_t& base, bool clamp = false) const;
    // The uncertainties at corner weights w of the cell with lower corner `base`, over its
    // solved corners, times inv (1 / their total weight): the one interpolation of them.
    void interpolate_uncertainty(size_t base, const float w[8], float inv, float out[kFitDims]) const;
    void init_derived();
    // The file's parts (rgb_cache_file.cpp): the header fields, the whole-file reader that
    // reports every problem, and the direct reader of a well-formed file.
    static void read_header(BinaryReader& r, const std::string& path, RgbCache& c, uint64_t& nx, uint64_t& na);
    static RgbCache load_buffered(const std::string& path);
    static bool load_direct(const std::string& path, uint64_t file_bytes, RgbCache& c);
    Eigen::Vector3d point_rgb(size_t point) const;
    void continuation(const InverseMap& inverse, const std::vector<size_t>& todo, const RgbCacheOptions& opt);
    void check_cells(const InverseMap& inverse, const RgbCacheOptions& opt);
    // Runs check_cells() itself to find the untrusted cells, then clears every trusted flag:
    // the caller runs check_cells() again on the moved lattice (build()).
    void consistency(const InverseMap& inverse, const std::vector<size_t>& todo, const RgbCacheOptions& opt);

    int m_n = 0;
    double m_min[3] = {0, 0, 0}, m_step[3] = {1, 1, 1};
    double m_min_occlusion = 0.2;
    double m_in_gamut_de00 = 1.0;
    uint64_t m_table_id = 0;
    uint64_t m_inverse_id = 0;
    std::string m_table_created;
    std::array<Warp, kParamCount> m_warp{};
    float m_minf[3] = {0, 0, 0}, m_inv_stepf[3] = {1, 1, 1};
    size_t m_corner[8] = {};   // point offset of corner c (bit 2 = w, bit 1 = c1, bit 0 = c2)
    std::vector<float> m_x;    // points x Slot::stride; an unsolved point is all zeros (valid 0)
    std::vector<float> m_aux;  // points x AuxSlot::stride
};

}  // namespace skinspace
