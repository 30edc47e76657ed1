#include "image/color_tags.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/LU>
#include <ImfChromaticities.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>

#include "color/srgb.h"
#include "image/oiio_plugin.h"

namespace skinspace {

namespace {

Eigen::Vector3d white_xyz(double x, double y) {
    if (!(y > 0)) throw std::invalid_argument("white point (" + std::to_string(x) + ", " + std::to_string(y) +
                                              ") has y <= 0: not a valid chromaticity");
    return {x / y, 1.0, (1.0 - x - y) / y};
}

Eigen::Matrix3d primaries_to_xyz(const Chromaticities& c) {
    const Eigen::Matrix3d m = rgb_to_xyz_matrix({c[0], c[1]}, {c[2], c[3]}, {c[4], c[5]}, white_xyz(c[6], c[7]));
    if (!std::isfinite(m.sum()) || std::abs(m.determinant()) < 1e-9)
        throw std::invalid_argument("chromaticities R(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ") G(" +
                                    std::to_string(c[2]) + ", " + std::to_string(c[3]) + ") B(" + std::to_string(c[4]) +
                                    ", " + std::to_string(c[5]) + ") define no RGB space (degenerate primaries)");
    return m;
}

// Bradford cone response (Lam 1985), the adaptation of the ACES and OCIO reference configs.
Eigen::Matrix3d bradford(const Eigen::Vector3d& from_white, const Eigen::Vector3d& to_white) {
    Eigen::Matrix3d b;
    b << 0.8951, 0.2664, -0.1614, -0.7502, 1.7135, 0.0367, 0.0389, -0.0685, 1.0296;
    const Eigen::Vector3d s = b * from_white, d = b * to_white;
    return b.inverse() * d.cwiseQuotient(s).asDiagonal() * b;
}

const Eigen::Matrix3d& working_to_xyz() {
    static const Eigen::Matrix3d m = primaries_to_xyz(kRec709Chromaticities);
    return m;
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string describe(const Chromaticities& c) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "chromaticities R(%.4g,%.4g) G(%.4g,%.4g) B(%.4g,%.4g) W(%.4g,%.4g)", c[0], c[1], c[2],
                  c[3], c[4], c[5], c[6], c[7]);
    return buf;
}

// A tag name -> the config's canonical name, or "" when it names nothing the config knows.
std::string resolve_tag(const WorkingSpaceConverter& probe, const std::string& tag) {
    const ColorSpaceConverter& cfg = probe.config();
    if (cfg.has_color_space(tag)) return cfg.canonical_name(tag);
    // OpenImageIO's generic names (what OIIO writes as oiio:ColorSpace).
    const std::string t = lower(tag);
    if (t == "linear" || t == "scene_linear" || t == "lin_rec709" || t == "lin_srgb") return probe.working_name();
    if (t == "srgb") {
        for (const char* n : {"sRGB - Texture", "srgb_tx", "texture_paint"})
            if (cfg.has_color_space(n)) return cfg.canonical_name(n);
    }
    if (t == "gammacorrected2.2" || t == "gamma2.2" || t == "gamma22") {
        for (const char* n : {"Gamma 2.2 Rec.709 - Texture", "g22_rec709_tx"})
            if (cfg.has_color_space(n)) return cfg.canonical_name(n);
    }
    return "";
}

std::string default_by_role(const ColorSpaceConverter& cfg, const std::string& reader_default) {
    const bool linear = reader_default.find("Linear") != std::string::npos;
    const std::vector<const char*> roles = linear ? std::vector<const char*>{"scene_linear"}
                                                  : std::vector<const char*>{"texture_paint", "color_picking"};
    for (const char* r : roles)
        if (cfg.has_color_space(r)) return cfg.canonical_name(r);
    return reader_default;
}

}  // namespace

Eigen::Matrix3d chromaticities_to_working_matrix(const Chromaticities& c) {
    const Eigen::Matrix3d to_xyz = primaries_to_xyz(c);
    const Eigen::Matrix3d adapt = bradford(white_xyz(c[6], c[7]), white_xyz(kRec709Chromaticities[6], kRec709Chromaticities[7]));
    return working_to_xyz().inverse() * adapt * to_xyz;
}

Eigen::Matrix3d xyz_d65_to_working_matrix() { return working_to_xyz().inverse(); }

bool same_chromaticities(const Chromaticities& a, const Chromaticities& b) {
    for (size_t i = 0; i < a.size(); ++i)
        if (!(std::abs(a[i] - b[i]) <= 1e-4)) return false;
    return true;
}

void apply_matrix(const Eigen::Matrix3f& m, float* rgb, size_t n) {
#pragma omp parallel for schedule(static)
    for (long ii = 0; ii < long(n); ++ii) {
        float* p = rgb + 3 * size_t(ii);
        const Eigen::Vector3f v = m * Eigen::Vector3f(p[0], p[1], p[2]);
        p[0] = v[0];
        p[1] = v[1];
        p[2] = v[2];
    }
}

std::optional<Chromaticities> chromaticities_of_space(const std::string& name) {
    const std::string n = lower(name);
    auto has = [&](const char* s) { return n.find(s) != std::string::npos; };
    if (has("acescg") || has("ap1") || has("acescc")) return kAcesAp1Chromaticities;
    if (has("aces2065") || has("ap0") || n == "aces") return kAcesAp0Chromaticities;
    if (has("p3") && (has("d65") || has("display"))) return kP3D65Chromaticities;
    if (has("2020")) return kRec2020Chromaticities;
    if (has("709") || has("srgb")) return kRec709Chromaticities;
    return std::nullopt;
}

ColorTag read_color_tag(const std::string& path) {
    ColorTag tag;
    bool exr = false;
    {
        FILE* f = std::fopen(path.c_str(), "rb");
        if (!f) throw std::runtime_error("cannot read image '" + path + "'");
        unsigned char magic[4] = {0, 0, 0, 0};
        exr = std::fread(magic, 1, 4, f) == 4 && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
        std::fclose(f);
    }
    tag.exr = exr;
    if (exr) {
        try {
            Imf::InputFile file(path.c_str());
            const Imf::Header& h = file.header();
            for (const char* key : {"colorSpace", "oiio:ColorSpace"})
                if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>(key); a && !a->value().empty()) {
                    tag.name = a->value();
                    tag.origin = std::string(key) + " attribute";
                    break;
                }
            if (Imf::hasChromaticities(h)) {
                const Imf::Chromaticities& c = Imf::chromaticities(h);
                tag.chromaticities = Chromaticities{c.red.x, c.red.y, c.green.x, c.green.y,
                                                    c.blue.x, c.blue.y, c.white.x, c.white.y};
            }
        } catch (const std::exception& e) {
            throw std::runtime_error("cannot read the header of '" + path + "': " + e.what());
        }
        return tag;
    }
    const OiioColorTag t = oiio_plugin().color_tag(path);
    tag.name = t.name;
    tag.origin = t.origin;
    return tag;
}

InputColorConverter::InputColorConverter(const std::string& path, const std::string& user_space,
                                         const std::string& ocio_config, const std::string& reader_default,
                                         std::string* warning) {
    if (warning) warning->clear();
    const ColorTag tag = read_color_tag(path);
    auto cfg = open_working_config(ocio_config);
    const WorkingSpaceConverter probe(cfg, user_space.empty() ? default_by_role(*cfg, reader_default) : user_space);
    const std::string tag_space = tag.name.empty() ? "" : resolve_tag(probe, tag.name);
    std::string chosen;
    if (!user_space.empty()) {
        chosen = cfg->canonical_name(user_space);  // throws listing the valid names
        std::string conflict;
        if (!tag.name.empty() && tag_space != chosen) {
            conflict = "'" + tag.name + "' (" + tag.origin + ")";
        } else if (tag.name.empty() && tag.chromaticities) {
            const Eigen::Matrix3d want = chromaticities_to_working_matrix(*tag.chromaticities);
            Eigen::Matrix3d have = Eigen::Matrix3d::Identity();
            float px[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
            probe.to_working(px, 3);  // probe's source is the user's space here
            for (int c = 0; c < 3; ++c)
                for (int r = 0; r < 3; ++r) have(r, c) = px[3 * c + r];
            if ((have - want).cwiseAbs().maxCoeff() > 1e-3) conflict = describe(*tag.chromaticities);
        }
        if (!conflict.empty() && warning)
            *warning = "'" + path + "' is tagged " + conflict + " but --colorspace '" + user_space +
                       "' was given; using --colorspace '" + chosen + "'";
    } else if (!tag.name.empty() && !tag_space.empty()) {
        chosen = tag_space;
    } else if (!tag.name.empty() && tag.exr && !tag.chromaticities) {
        std::string valid;
        for (const std::string& n : cfg->color_space_names()) valid += (valid.empty() ? "" : ", ") + ("'" + n + "'");
        throw std::runtime_error("'" + path + "' is tagged colour space '" + tag.name + "' (" + tag.origin +
                                 "), which the OCIO config " + cfg->config_path() + " does not know; valid: " + valid +
                                 ". Give --colorspace NAME to say what the pixels are, or --ocio-config with a config "
                                 "that has it");
    } else if (tag.chromaticities) {
        // (With a colorSpace name the config lacks, e.g. a studio config reading our own
        // "Linear Rec.709 (sRGB)" output: the primaries still say what the pixels are.)
        if (!tag.name.empty() && warning)
            *warning = "'" + path + "' is tagged '" + tag.name + "' (" + tag.origin + "), not a colour space of " +
                       cfg->config_path() + "; using its " + describe(*tag.chromaticities);
        // The matrix path even for Rec.709 primaries: the config's working space may be an
        // interchange space (working_space.h), and these values are linear Rec.709 already.
        m_identity = same_chromaticities(*tag.chromaticities, kRec709Chromaticities);
        if (!m_identity) m_matrix = chromaticities_to_working_matrix(*tag.chromaticities).cast<float>();
        m_source = m_identity ? std::string(kWorkingColorSpace) : describe(*tag.chromaticities);
        return;
    } else {
        if (!tag.name.empty() && warning)
            *warning = "'" + path + "' is tagged '" + tag.name + "' (" + tag.origin + "), not a colour space of " +
                       cfg->config_path() + "; assuming the default '" + default_by_role(*cfg, reader_default) +
                       "' (give --colorspace to say otherwise)";
        chosen = default_by_role(*cfg, reader_default);
    }
    m_ocio = std::make_unique<WorkingSpaceConverter>(cfg, chosen);
    m_source = m_ocio->source_name();
    m_identity = m_ocio->identity();
}

void InputColorConverter::to_working(float* rgb, size_t n) const {
    if (m_identity && !m_ocio) return;
    if (m_ocio) m_ocio->to_working(rgb, n);
    else apply_matrix(m_matrix, rgb, n);
}

}  // namespace skinspace
