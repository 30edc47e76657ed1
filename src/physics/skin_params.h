#pragma once
// The five biophysical parameters of a skin tone (MODEL.md "Parameters").
// Fractions are dimensionless in (0, 1]; thickness in micrometres.

namespace skinspace {

struct SkinParams {
    double melanin = 0.05;          // V_m, melanosome volume fraction of the epidermis
    double eumelanin_ratio = 0.7;   // phi_m, eumelanin share of melanin
    double blood = 0.02;            // V_b, blood volume fraction of the dermis
    double oxygenation = 0.75;      // s, oxy-haemoglobin share of haemoglobin
    double thickness_um = 100;      // t, epidermis thickness
};

}  // namespace skinspace
