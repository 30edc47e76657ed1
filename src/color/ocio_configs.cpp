#include "color/ocio_configs.h"

#include <OpenColorIO/OpenColorIO.h>

#include <stdexcept>

#include "color/ocio_convert.h"
#include "core/paths.h"

namespace skinspace {

std::vector<std::string> ocio_config_names() { return {"skinspace", "aces-cg"}; }

std::string resolve_ocio_config(const std::string& name_or_path) {
    if (name_or_path.empty() || name_or_path == "skinspace") return default_ocio_config_path();
    // The built-in name of the config that is shipped as a file means that file on any OCIO.
    if (name_or_path == "aces-cg" || name_or_path == "aces" ||
        name_or_path == "ocio://cg-config-v1.0.0_aces-v1.3_ocio-v2.1")
        return config_dir() + "/ocio/cg-config-v1.0.0_aces-v1.3_ocio-v2.1.ocio";
    if (name_or_path.rfind("ocio://", 0) == 0) {
#if OCIO_VERSION_HEX < 0x02020000
        // Built-in configs (ocio://default, ocio://cg-config-...) arrived in OCIO 2.2;
        // Config::CreateFromFile of 2.1 reads "ocio://..." as a file name and fails obscurely.
        throw std::runtime_error("OCIO config '" + name_or_path + "': built-in ocio:// configs need OpenColorIO >= 2.2, "
                                 "this build has " + OCIO_VERSION +
                                 "; use --ocio-config aces-cg (the ACES CG config that OCIO 2.2 calls ocio://default, shipped as a file) "
                                 "or a path to a .ocio file");
#endif
    }
    return name_or_path;
}

}  // namespace skinspace
