#pragma once
// run_demo: `skinspace demo`: a synthetic face with known maps (demo_face.h) is rendered
// through the forward map into an albedo EXR (half float, linear Rec.709, as a capture would
// be stored), inverted like any user image (invert_texture), and each recovered map compared
// with the truth.
// Files in out_dir: albedo.exr (the input), albedo.png (sRGB preview), truth_maps.exr (the
// known maps, same layers as a maps file), maps.exr (the inversion), previews/ when asked.
// Reported: the closure (CIEDE2000 between forward(inverse(rgb)) and rgb = the fit residual)
// and, per map, the median and 90th-percentile absolute error and the median relative error.
// Thread-safety: call from one thread (OpenMP inside).
#include <string>
#include <vector>

#include "image/demo_face.h"
#include "image/texture_invert.h"

namespace skinspace {

struct DemoOptions {
    int width = 1024, height = 1024;
    uint32_t seed = 1;
    std::string out_dir = "skinspace_demo";
    std::string table_path;
    bool previews = false;
    bool progress = true;
};

struct MapError {
    std::string name;
    double median_abs = 0, p90_abs = 0, median_rel = 0;
};

struct DemoReport {
    TextureInvertSummary invert;
    double closure_median_de00 = 0, closure_p99_de00 = 0;
    std::vector<MapError> errors;  // five parameters, then occlusion
    std::string albedo_path, truth_path, maps_path;
    std::string prior;  // the prior the face is drawn from and inverted with (describe_prior)
};

// The face's skin for an inverse: MODEL.md's typical face (FaceSkin{}) when the inverse's
// resolved prior is the typical box, else face_skin_for_box of its skin prior (demo_face.h).
// `options` may be raw (InverterSetup::inverse) or resolved (InverseMap::options()).
FaceSkin face_skin_for_inverse(const SkinTable& table, const InverseOptions& options);

DemoReport run_demo(const Inverter& inverter, const DemoOptions& options);

// The report as the text table `skinspace demo` prints.
std::string format_demo_report(const DemoReport& report);

// Renders albedo = o * albedo(params) in working linear sRGB (n x 3 floats).
void render_albedo(const ForwardMap& forward, const std::array<const float*, kParamCount>& params,
                   const float* occlusion, size_t n, float* rgb);

}  // namespace skinspace
