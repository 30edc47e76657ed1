#pragma once
// The skin prior of a model: where measured skin lies in that model's parameter space. The
// inverse (inverse/inverse_map.h) uses it to choose within each colour's family of exact
// solutions; it never trades the colour for it. Optional section [skin_prior] of a model TOML,
// written by `skinspace calibrate` from its per-spectrum fits (config/CALIBRATION.md). The bake
// ignores it; the table keeps it in its stored model text, so a table carries its own prior.
//
//   [skin_prior]
//   source = "..."                      # how the numbers were obtained
//   min = [m, e, b, x, t]               # the box the prior is uniform in; natural units in the
//   max = [m, e, b, x, t]               #   order melanin, eumelanin_ratio, blood, oxygenation,
//   center = [m, e, b, x, t]            #   thickness_um (um); center inside [min, max]
//   occlusion_min = 0.78                # o ~ U[occlusion_min, 1] with probability 1 - unoccluded
//   occlusion_center = 0.86             # o the fit's prior term pulls to, in [occlusion_min, 1]
//   unoccluded_fraction = 0             # probability of o = 1 exactly, in [0, 1)
//
// Without the section the inverse keeps MODEL.md's typical box (physics/skin_params.h).
// Pure functions; thread-safe.
#include <array>
#include <optional>
#include <string>

namespace skinspace {

class TomlReader;

struct SkinPrior {
    std::array<double, 5> min{}, max{}, center{};  // melanin .. thickness_um (um)
    double occlusion_min = 0.3, occlusion_center = 0.8, unoccluded_fraction = 0.5;
    std::string source;
};

// Reads [skin_prior] when the file has it (the keys are then marked read); validates every
// value (5 numbers per list, fractions in (0, 1], thickness in [1, 5000] um, min < max, center
// inside, occlusion values as above) and fails through the reader, naming the key and range.
std::optional<SkinPrior> read_skin_prior(TomlReader& reader);

// The skin prior of a stored model text (a table's provenance.model_toml); nullopt when it has
// none. Throws std::runtime_error naming `name` for a malformed section.
std::optional<SkinPrior> skin_prior_of_model_text(const std::string& model_toml, const std::string& name);

// The section as TOML text (what calibrate writes), numbers with 6 significant digits.
std::string skin_prior_toml(const SkinPrior& prior);

}  // namespace skinspace
