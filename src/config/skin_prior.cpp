#include "config/skin_prior.h"

#include <cmath>
#include <cstdio>

#include "config/toml_reader.h"

namespace skinspace {
namespace {

constexpr const char* kAxes[5] = {"melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um"};

std::array<double, 5> five(TomlReader& r, const std::string& key) {
    // Fractions may be as small as the table's ranges allow (1e-6); thickness in um.
    const std::vector<double> v = r.numbers(key, 0, 5000);
    if (v.size() != 5)
        r.fail(key, "has " + std::to_string(v.size()) +
                        " numbers; give 5: melanin, eumelanin_ratio, blood, oxygenation, thickness_um");
    std::array<double, 5> a{};
    for (int d = 0; d < 5; ++d) {
        const double hi = d == 4 ? 5000.0 : 1.0, lo = d == 4 ? 1.0 : 0.0;
        if (!(v[size_t(d)] >= lo && v[size_t(d)] <= hi))
            r.fail(key, std::string(kAxes[d]) + " = " + std::to_string(v[size_t(d)]) + " outside [" +
                            std::to_string(lo) + ", " + std::to_string(hi) + "]");
        a[size_t(d)] = v[size_t(d)];
    }
    return a;
}

}  // namespace

std::optional<SkinPrior> read_skin_prior(TomlReader& r) {
    if (!r.has("skin_prior")) return std::nullopt;
    SkinPrior p;
    p.source = r.string("skin_prior.source");
    p.min = five(r, "skin_prior.min");
    p.max = five(r, "skin_prior.max");
    p.center = five(r, "skin_prior.center");
    for (int d = 0; d < 5; ++d) {
        if (!(p.min[size_t(d)] < p.max[size_t(d)]))
            r.fail("skin_prior.max", std::string(kAxes[d]) + ": max " + std::to_string(p.max[size_t(d)]) +
                                         " must exceed min " + std::to_string(p.min[size_t(d)]));
        if (!(p.center[size_t(d)] >= p.min[size_t(d)] && p.center[size_t(d)] <= p.max[size_t(d)]))
            r.fail("skin_prior.center", std::string(kAxes[d]) + " = " + std::to_string(p.center[size_t(d)]) +
                                            " outside its box [" + std::to_string(p.min[size_t(d)]) + ", " +
                                            std::to_string(p.max[size_t(d)]) + "]");
    }
    p.occlusion_min = r.number("skin_prior.occlusion_min", 1e-3, 0.999);
    p.occlusion_center = r.number("skin_prior.occlusion_center", p.occlusion_min, 1);
    p.unoccluded_fraction = r.number("skin_prior.unoccluded_fraction", 0, 0.999);
    return p;
}

std::optional<SkinPrior> skin_prior_of_model_text(const std::string& model_toml, const std::string& name) {
    // The text was validated whole when the table was baked (parse_model_config + finish);
    // here only the prior is read, so no table file it names has to exist on this machine.
    TomlReader r = TomlReader::from_string(model_toml, name);
    return read_skin_prior(r);
}

std::string skin_prior_toml(const SkinPrior& p) {
    auto list = [](const std::array<double, 5>& a) {
        std::string s = "[";
        for (int d = 0; d < 5; ++d) {
            char b[32];
            std::snprintf(b, sizeof b, "%s%.6g", d ? ", " : "", a[size_t(d)]);
            s += b;
        }
        return s + "]";
    };
    char occ[160];
    std::snprintf(occ, sizeof occ, "occlusion_min = %.6g\nocclusion_center = %.6g\nunoccluded_fraction = %.6g\n",
                  p.occlusion_min, p.occlusion_center, p.unoccluded_fraction);
    std::string s = "[skin_prior]  # where measured skin lies in this model; the inverse's prior (config/CALIBRATION.md)\n";
    s += "# order: melanin, eumelanin_ratio, blood, oxygenation, thickness_um (um)\n";
    s += "source = \"";
    for (char c : p.source) s += (c == '"' || c == '\\') ? '\'' : c;
    s += "\"\n";
    s += "min = " + list(p.min) + "\nmax = " + list(p.max) + "\ncenter = " + list(p.center) + "\n" + occ;
    return s;
}

}  // namespace skinspace
