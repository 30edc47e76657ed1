#pragma once
// invert_texture: a colour image (albedo) -> a maps EXR of skin parameters, occlusion, fit
// quality and uncertainty (layers in map_layers.h). What `skinspace invert IMAGE` runs.
//
// Streaming: the image is read, converted (OCIO: source space -> working linear sRGB),
// inverted and written `strip_rows` rows at a time, so memory is bounded by the strip
// (~0.3 KB a pixel of strip) plus the table and cache, whatever the image size.
//
// Pixels: the mask (optional, same size; weight > 0.5 = inverted) leaves the others with
// params 0, fit.mask 0, in_gamut 0 and their albedo passed through. Bad pixels (NaN, Inf,
// negative, zero, out of the skin gamut) never stop a run: they get finite params (the
// prior's centre for non-finite input), in_gamut 0, and are counted in the summary.
//
// Method: any Inverter (inverse/inverter.h: flann, cache, mlp), called once a strip; its name is
// recorded in the maps' attributes.
//
// Output is atomic (LayeredExrWriter); a failure or Ctrl-C leaves no file at `output`. Strip k is
// compressed and written on a writer thread while strip k + 1 is inverted (two sets of planes).
// Thread-safety: runs OpenMP inside. Calls on different inputs and outputs may run concurrently
// from several threads sharing one (immutable) Inverter, each thread with its own OpenMP
// team size (what `invert` does with tiles in flight, tools/skinspace/tile_pool.h); with
// OpenMP nesting off (the default).
#include <cstdint>
#include <string>

#include "image/exr_layers.h"
#include "inverse/exposure.h"
#include "inverse/inverter.h"

namespace skinspace {

// PIZ: lossless, the fastest of OpenEXR's compressors that still halves HALF data (4K maps,
// texture_tool: 141 MB at 17.7 CPU s vs ZIP 146 MB at 20.3 s, RLE 243 MB at 14.7 s).
inline ExrWriteOptions default_map_exr_options() {
    ExrWriteOptions o;
    o.compression = "piz";
    return o;
}

struct TextureInvertOptions {
    std::string color_space;               // source space (OCIO name); "" = the reader's default
    std::string ocio_config;               // "" = $OCIO if set, else the shipped config
    std::string output_color_space;        // albedo layers' space (OCIO name); "" = working linear Rec.709
    std::string layer;                     // EXR layer of the input ("" = auto)
    std::string mask_path;                 // optional weight image of the same size
    std::string table_path;                // recorded in the output's attributes
    int strip_rows = 64;
    bool progress = true;
    // Storage of params.* and params.occlusion: HALF (default) or FLOAT. HALF keeps 11
    // significant bits (relative step <= 4.9e-4: melanin 0.05 +- 2.4e-5, thickness 130 um
    // +- 0.06 um), 10-100x below the inversion's own uncertainty (uncertainty.*), at half the
    // bytes to compress and write (4K: 36 instead of 48 bytes a pixel). The other layers:
    // albedo FLOAT (HALF when the input is HALF and needs no conversion, or 8-bit: nothing is lost),
    // fit.* and uncertainty.* HALF (indicators, not data).
    bool half_params = true;
    ExrWriteOptions exr = default_map_exr_options();  // compression etc.; attributes are added
    // Exposure (inverse/exposure.h): the working-space colours are multiplied by this gain before
    // the inverse; the albedo layers hold the calibrated colours (input x gain), so `reconstruct`
    // reproduces what was inverted, and the attribute skinspace:exposure records the gain.
    double exposure = 1.0;
    // When set, the summary's exposure histogram is filled from the inverted pixels' own
    // colours (before the gain): the out-of-gamut warning and its suggested gain.
    const GamutCeiling* ceiling = nullptr;
};

struct TextureInvertSummary {
    int width = 0, height = 0;
    std::string source_color_space;
    std::string color_warning;  // the input's colour tag disagrees with --colorspace, or is unknown
    uint64_t pixels = 0, inverted = 0, in_gamut = 0;
    uint64_t non_finite = 0, non_positive = 0;  // bad input pixels (flagged, in_gamut 0)
    InverterStats cache;                        // method cache: lookups taken, refined, missed
    double residual_median_de00 = 0, residual_p99_de00 = 0;  // over inverted, finite pixels
    // write: the time spent waiting for the writer thread and the final commit (the rest of the
    // writing overlaps the next strip's read, convert and invert).
    double seconds_read = 0, seconds_convert = 0, seconds_invert = 0, seconds_write = 0;
    double exposure = 1.0;              // the gain applied
    ExposureHistogram exposure_hist;    // with options.ceiling: of the inverted pixels before the gain
};

// What the exposure pass read, kept for the inverse of the same input so that nothing is read
// twice: the mask and, when it fits kKeepWorkingBytes, the whole image in the working space
// (27 Mpx: 324 MB; measured on the shared capture, reading and converting it and decoding its
// mask again cost ~3.5 s of 14).
constexpr uint64_t kKeepWorkingBytes = uint64_t(1) << 30;
struct PreparedTexture {
    std::string input, mask_path;
    int width = 0, height = 0;
    std::vector<float> mask;     // empty without a mask
    std::vector<float> working;  // height x width x 3 (before any gain), or empty: re-read
};

// `prepared` (optional): from texture_exposure_histogram on the same input and mask; used when
// it matches them, else ignored.
TextureInvertSummary invert_texture(const Inverter& inverter, const std::string& input, const std::string& output,
                                    const TextureInvertOptions& options, const PreparedTexture* prepared = nullptr);

// The exposure histogram of the pixels invert_texture would invert (mask, colour space and
// layer of `options`; its exposure is ignored), read and converted in strips: the pass before
// the inverse that `--exposure auto` needs. Add several tiles' histograms for one gain per face.
// With `keep`, the mask and (within kKeepWorkingBytes) the converted image are kept there.
ExposureHistogram texture_exposure_histogram(const GamutCeiling& ceiling, const std::string& input,
                                             const TextureInvertOptions& options, PreparedTexture* keep = nullptr);

}  // namespace skinspace
