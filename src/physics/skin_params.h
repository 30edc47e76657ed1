#pragma once
// The five biophysical parameters of a skin tone (MODEL.md "Parameters"): their names, axis
// order, units, and the typical-skin box. The one owner of these definitions: tables, maps,
// the inverse, the MLP and the tools all take them from here.
// Fractions are dimensionless in (0, 1]; thickness in micrometres. Header-only constants.
#include <array>

namespace skinspace {

struct SkinParams {
    double melanin = 0.05;          // V_m, melanosome volume fraction of the epidermis
    double eumelanin_ratio = 0.7;   // phi_m, eumelanin share of melanin
    double blood = 0.02;            // V_b, blood volume fraction of the dermis
    double oxygenation = 0.75;      // s, oxy-haemoglobin share of haemoglobin
    double thickness_um = 100;      // t, epidermis thickness
};

// Axis order of every table, map and array of parameters (thickness fastest in a table).
constexpr int kParamCount = 5;
inline constexpr std::array<const char*, kParamCount> kParamNames = {"melanin", "eumelanin_ratio", "blood",
                                                                     "oxygenation", "thickness_um"};
// The maps' occlusion o in (0, 1] after the parameters (rgb = o * albedo(params)).
inline constexpr const char* kOcclusionName = "occlusion";

using ParamArray = std::array<double, kParamCount>;

inline ParamArray params_to_array(const SkinParams& p) {
    return {p.melanin, p.eumelanin_ratio, p.blood, p.oxygenation, p.thickness_um};
}
inline SkinParams array_to_params(const ParamArray& a) { return SkinParams{a[0], a[1], a[2], a[3], a[4]}; }

// Typical skin (MODEL.md "typical ranges"): the box the inverse's prior walls off and the
// acceptance tones are drawn from, and its centre (the prior's fixed centre, the start of
// colours without a posterior, the MLP's answer for invalid input).
inline constexpr ParamArray kTypicalSkinMin = {0.005, 0.70, 0.001, 0.6, 50};
inline constexpr ParamArray kTypicalSkinMax = {0.43, 0.78, 0.2, 0.9, 250};
inline constexpr ParamArray kTypicalSkinCenter = {0.1, 0.74, 0.03, 0.75, 130};

}  // namespace skinspace
