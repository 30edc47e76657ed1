// The prior's source (inverse_map.h): the table's skin prior or MODEL.md's typical box.
#include <stdexcept>

#include "config/skin_prior.h"
#include "inverse/inverse_map.h"

namespace skinspace {

PriorSource parse_prior_source(const std::string& name) {
    if (name == "table") return PriorSource::table;
    if (name == "typical") return PriorSource::typical;
    throw std::invalid_argument("unknown prior '" + name +
                                "': choose table (the table's skin prior, else the typical box) or typical (MODEL.md's typical box)");
}

const char* prior_source_name(PriorSource s) { return s == PriorSource::table ? "table" : "typical"; }

InverseOptions resolve_prior(const SkinTable& table, InverseOptions o) {
    if (o.prior_source == PriorSource::table) {
        if (auto p = skin_prior_of_model_text(table.provenance.model_toml, "the table's model")) {
            o.prior.typical_min = p->min;
            o.prior.typical_max = p->max;
            o.prior.center_value = p->center;
            o.prior.occlusion_center = p->occlusion_center;
            o.posterior.occlusion_min = p->occlusion_min;
            o.posterior.unoccluded_fraction = p->unoccluded_fraction;
        }
    }
    if (o.unoccluded_override >= 0) o.posterior.unoccluded_fraction = o.unoccluded_override;
    o.prior_source = PriorSource::typical;
    o.unoccluded_override = -1;
    return o;
}

std::string describe_prior(const SkinTable& table, PriorSource source) {
    if (source == PriorSource::table)
        if (auto p = skin_prior_of_model_text(table.provenance.model_toml, "the table's model"))
            return "the table's skin prior (" + p->source + ")";
    return "MODEL.md's typical box";
}

}  // namespace skinspace
