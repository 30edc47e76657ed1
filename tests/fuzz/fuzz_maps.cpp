// libFuzzer target: the maps input of `skinspace reconstruct` and `skinspace edit`
// (image/reconstruct.h, image/edit_maps.h, image/maps_check.h) on arbitrary bytes saved as a
// maps EXR, rendered and edited with the shipped table (lut/default.h5, loaded once). Refusing
// the file with a std::exception is the expected outcome; a crash, sanitizer report, hang or
// runaway allocation is a bug, and so is a NaN or Inf in a rendered pixel not flagged in
// fit.invalid. Seeds: tests/fuzz/maps/seeds (maps EXRs made by `skinspace invert`, one with NaN
// / out-of-range values, one without a table id).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "forward/forward_map.h"
#include "fuzz_support.h"
#include "image/edit_maps.h"
#include "image/map_layers.h"
#include "image/reconstruct.h"
#include "inverse/maps_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace skinspace;
    static const ForwardMap forward(load_map_table(""));
    static const std::string in_path = fuzz::scratch_path("maps.exr");
    static const std::string out_path = in_path + ".out.exr";
    fuzz::write_file(in_path, data, size);
    try {
        LayeredExrReader in(in_path);
        require_maps_layers(in);
        // Bound the work a header can ask for (the CLI streams any size).
        if (long(in.width()) * long(in.height()) > (1 << 16)) return 0;
        (void)check_maps_table(in, forward.table(), "lut/default.h5", true);
        ReconstructOptions r;
        r.progress = false;
        r.bands_nm = {850};
        reconstruct_albedo(forward, in_path, out_path, r);
        LayeredExrReader out(out_path);
        const size_t n = size_t(out.width()) * size_t(out.height());
        std::vector<float> R(n), band(n), invalid(n);
        out.read_rows(0, out.height(), {"R", "band.850nm.Y", "fit.invalid"}, {R.data(), band.data(), invalid.data()});
        for (size_t i = 0; i < n; ++i)
            if (invalid[i] == 0 && in.has_channel(kMaskLayer) == false && !(std::isfinite(R[i]) && std::isfinite(band[i])))
                __builtin_trap();  // a non-finite render that is not flagged
        EditOptions e;
        e.edits = {parse_param_edit("melanin", "x1.3"), parse_param_edit("occlusion", "=1")};
        edit_maps(forward, in_path, out_path, e);
    } catch (const std::exception&) {
    }
    std::remove(out_path.c_str());
    return 0;
}
