#pragma once
// Colour tags of an input image and the conversion they call for: what `invert` does when the
// user names no --colorspace.
//
// Tags read (read_color_tag):
//   EXR: the `chromaticities` attribute (primaries and white, CIE 1931 xy) and a string
//        `colorSpace` or `oiio:ColorSpace` attribute (an OCIO colour-space name, alias or role).
//   PNG / JPEG / TIFF / others (OpenImageIO): `oiio:ColorSpace` as OIIO reports it from the
//        file (sRGB chunk, EXIF ColorSpace = 1), else an embedded ICC profile whose description
//        names sRGB or Display P3.
// Resolution (InputColorConverter), first match wins:
//   1. --colorspace given: that space. A tag that says otherwise (another colour space, or
//      chromaticities whose matrix to the working space differs by > 1e-3) is a warning naming both.
//   2. a colorSpace / oiio:ColorSpace name: the config's space of that name, alias or role;
//      OIIO's generic names map as "Linear" -> linear Rec.709, "sRGB" -> "sRGB - Texture". An EXR
//      whose tag names no known space is refused, listing the valid names (--colorspace
//      overrides) unless it also has chromaticities (then 3. applies, with a warning); for
//      other formats an unknown tag is a warning and the default is used.
//   3. chromaticities: the matrix from those primaries and white to linear Rec.709 / D65 with
//      Bradford chromatic adaptation (the convention of the shipped and ACES configs:
//      ACEScg (1,0,0) -> linear sRGB (1.705051, -0.130256, -0.024003)); Rec.709 / D65
//      chromaticities (within 1e-4) are the working space itself.
//   4. the default by the config's roles: scene-linear files (EXR, float TIFF) -> role
//      scene_linear; 8/16-bit files -> role texture_paint, else color_picking; a config
//      without the role -> the reader's default name ("Linear Rec.709 (sRGB)", "sRGB - Texture").
// Thread-safety: read_color_tag is reentrant; an InputColorConverter's to_working is const and
// may be called concurrently (OpenMP inside).
#include <array>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "image/working_space.h"

namespace skinspace {

// Red x, y, green x, y, blue x, y, white x, y (CIE 1931).
using Chromaticities = std::array<double, 8>;
inline constexpr Chromaticities kRec709Chromaticities = {0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290};
inline constexpr Chromaticities kAcesAp0Chromaticities = {0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.0770, 0.32168, 0.33767};
inline constexpr Chromaticities kAcesAp1Chromaticities = {0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767};
inline constexpr Chromaticities kP3D65Chromaticities = {0.680, 0.320, 0.265, 0.690, 0.150, 0.060, 0.3127, 0.3290};
inline constexpr Chromaticities kRec2020Chromaticities = {0.708, 0.292, 0.170, 0.797, 0.131, 0.046, 0.3127, 0.3290};

// RGB in `c` -> linear Rec.709 / D65 (chromaticity-defined white 0.3127, 0.3290), Bradford
// adaptation from c's white to D65. Throws std::invalid_argument for degenerate primaries
// (a singular matrix, y <= 0 for the white), naming the values.
Eigen::Matrix3d chromaticities_to_working_matrix(const Chromaticities& c);
// CIE XYZ (D65) -> linear Rec.709, the OCIO "cie_xyz_d65_interchange" convention.
Eigen::Matrix3d xyz_d65_to_working_matrix();
// Within 1e-4 of each other, every coordinate.
bool same_chromaticities(const Chromaticities& a, const Chromaticities& b);
// In place, n interleaved RGB pixels: rgb = m * rgb (OpenMP over pixels).
void apply_matrix(const Eigen::Matrix3f& m, float* rgb, size_t n);
// Chromaticities of a colour space known by (canonical) name or common alias: linear and
// encoded Rec.709 / sRGB, ACEScg, ACES2065-1, ACEScc(t), P3-D65, Rec.2020; nullopt otherwise.
std::optional<Chromaticities> chromaticities_of_space(const std::string& name);

struct ColorTag {
    std::string name;    // colour-space name in the file; "" = none
    std::string origin;  // where: "colorSpace attribute", "oiio:ColorSpace", "ICC profile", ...
    std::optional<Chromaticities> chromaticities;
    bool exr = false;    // an OpenEXR file (by magic number)
};
// Opens only the header. Throws std::runtime_error naming the file when it cannot be read.
ColorTag read_color_tag(const std::string& path);

class InputColorConverter {
public:
    // path: the image (tags read from it); user_space: --colorspace ("" = none);
    // ocio_config: --ocio-config ("" = $OCIO, else the shipped one); reader_default: the
    // reader's default_color_space(). Throws as above; `warning` (if non-null) receives the
    // conflict / unknown-tag warning ("" = none).
    InputColorConverter(const std::string& path, const std::string& user_space, const std::string& ocio_config,
                        const std::string& reader_default, std::string* warning = nullptr);
    // What was chosen, for summaries and the maps' attributes: an OCIO name, or
    // "chromaticities R(x,y) G(x,y) B(x,y) W(x,y)".
    const std::string& source_name() const { return m_source; }
    bool identity() const { return m_identity; }
    void to_working(float* rgb, size_t n) const;

private:
    std::unique_ptr<WorkingSpaceConverter> m_ocio;  // null on the chromaticities path
    Eigen::Matrix3f m_matrix = Eigen::Matrix3f::Identity();
    std::string m_source;
    bool m_identity = false;
};

}  // namespace skinspace
