#pragma once
// OCIO configs by name: what `--ocio-config NAME` and $OCIO accept besides a file path.
//
//   ""                        the shipped skinspace config (config/ocio/config.ocio)
//   "skinspace"               the same, by name
//   "aces-cg"                 the shipped ACES CG config for OCIO 2.1
//                             (config/ocio/cg-config-v1.0.0_aces-v1.3_ocio-v2.1.ocio, BSD-3,
//                             licence beside it): "ACEScg", "ACES2065-1", "sRGB - Texture",
//                             "Linear Rec.709 (sRGB)" and its aliases ("lin_srgb",
//                             "Utility - Linear - sRGB", "ACES - ACEScg", ...)
//   "ocio://cg-config-v1.0.0_aces-v1.3_ocio-v2.1"   the same shipped file, on any OCIO
//   "ocio://..."              other built-in configs: need OCIO >= 2.2 at build time; with an
//                             older OCIO (Debian 12 has 2.1.2) an error says so and names
//                             "aces-cg", the same ACES CG config shipped as a file
//   anything else             a path to a .ocio file, returned unchanged
// Pure string mapping (no file is opened); thread-safe. Throws std::runtime_error only for
// "ocio://" with OCIO < 2.2.
#include <string>
#include <vector>

namespace skinspace {

std::string resolve_ocio_config(const std::string& name_or_path);

// The names resolve_ocio_config() maps to shipped files ("skinspace", "aces-cg").
std::vector<std::string> ocio_config_names();

}  // namespace skinspace
