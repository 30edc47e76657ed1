// libskinspace_oiio.so: the OpenImageIO side of image/oiio_plugin.h. Built as a MODULE with
// hidden visibility; its one exported symbol is skinspace_oiio_plugin().
#include <OpenImageIO/imageio.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "core/input_limits.h"
#include "image/image_integrity.h"
#include "image/oiio_plugin.h"

namespace skinspace {
namespace {

// OpenImageIO joins several errors with newlines; an error is one line (main prints it after
// "skinspace: error: "), so they are joined with "; ".
std::string one_line(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    for (size_t i = 0; (i = s.find('\n', i)) != std::string::npos;) s.replace(i, 1, "; ");
    return s;
}

class Image final : public OiioImage {
public:
    Image(const std::string& path, const std::string& format, int min_channels) : m_path(path) {
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);  // never premultiply alpha into colour
        m_in = OIIO::ImageInput::create(format);  // a format name: no file is probed
        if (!m_in) throw std::runtime_error("cannot read image '" + path + "': this build has no " + format + " reader");
        OIIO::ImageSpec spec_read;
        if (!m_in->open(path, spec_read, config)) {
            std::string why = one_line(m_in->geterror());
            if (why.empty()) why = one_line(OIIO::geterror());
            m_in.reset();
            throw std::runtime_error("cannot read image '" + path + "' as " + format + ": " +
                                     (why.empty() ? "damaged file or another format than its extension says" : why));
        }
        const OIIO::ImageSpec& spec = m_in->spec();
        width = spec.width;
        height = spec.height;
        channels = spec.nchannels;
        // Before any pixel is decoded: the declared size within the limit and within what the
        // file can hold, and the file complete (a JPEG cut short decodes its missing rows as grey).
        check_image_dimensions(path, spec.width, spec.height);
        check_image_integrity(path, format, spec.width, spec.height, spec.nchannels, spec.format.size(),
                              spec.get_string_attribute("compression"));
        format_name = m_in->format_name();
        is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF ||
                   spec.format.basetype == OIIO::TypeDesc::DOUBLE;
        integer_bits = is_float ? 0 : int(8 * spec.format.size());
        if (width <= 0 || height <= 0)
            throw std::runtime_error("image '" + path + "' is empty (" + std::to_string(width) + " x " +
                                     std::to_string(height) + " pixels)");
        if (channels < min_channels)
            throw std::runtime_error("image '" + path + "' has " + std::to_string(channels) + " channel" +
                                     (channels == 1 ? "" : "s") + "; " + std::to_string(min_channels) +
                                     " are needed (R, G, B) for skin inversion");
    }
    ~Image() override {
        if (m_in) m_in->close();
    }
    void read_channels(int row0, int rows, int nch, float* out) override {
        const OIIO::ImageSpec& spec = m_in->spec();
        // A reader that recovers from damage (libjpeg fills missing rows) still reports it as
        // an error or warning: both fail the read, so a damaged file is never inverted.
        const bool ok = m_in->read_scanlines(0, 0, spec.y + row0, spec.y + row0 + rows, 0, 0, nch,
                                             OIIO::TypeDesc::FLOAT, out);
        if (!ok || m_in->has_error()) {
            std::string why = one_line(m_in->geterror());
            throw std::runtime_error("cannot read image '" + m_path + "' rows " + std::to_string(row0) + ".." +
                                     std::to_string(row0 + rows - 1) + ": " + (why.empty() ? "read failed" : why) +
                                     " (truncated or damaged file?)");
        }
    }

private:
    std::string m_path;
    std::unique_ptr<OIIO::ImageInput> m_in;
};

std::unique_ptr<OiioImage> open_image(const std::string& path, const std::string& format, int min_channels) {
    return std::make_unique<Image>(path, format, min_channels);
}

OiioColorTag color_tag(const std::string& path) {
    OiioColorTag tag;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return tag;  // the reader reports the format problem with its own message
    const OIIO::ImageSpec& spec = in->spec();
    const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
    if (!cs.empty()) {
        tag.name = cs;
        tag.origin = "oiio:ColorSpace (file metadata)";
    }
    if (const OIIO::ParamValue* icc = spec.find_attribute("ICCProfile"); icc && tag.name.empty()) {
        // The profile's description tag names the space; the common ones are recognised by name.
        const char* bytes = static_cast<const char*>(icc->data());
        const std::string text(bytes, bytes + icc->datasize());
        if (text.find("Display P3") != std::string::npos) tag.name = "Display P3";
        else if (text.find("sRGB") != std::string::npos) tag.name = "sRGB";
        else tag.name = "(unrecognised ICC profile)";
        tag.origin = "ICC profile";
    }
    if (tag.name.empty() && spec.get_int_attribute("Exif:ColorSpace", 0) == 1) {
        tag.name = "sRGB";
        tag.origin = "EXIF ColorSpace";
    }
    in->close();
    return tag;
}

std::string write_png8(const std::string& path, int width, int height, const uint8_t* rgb, const std::string& description) {
    auto out = OIIO::ImageOutput::create("png");
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    if (!description.empty()) spec.attribute("ImageDescription", description);
    const bool written = out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::UINT8, rgb) && out->close();
    std::string why = written ? "" : (out ? out->geterror() : OIIO::geterror());
    if (written) {  // read it back: a full disk can leave a truncated PNG that close() accepted
        auto in = OIIO::ImageInput::open(path);
        std::vector<uint8_t> back(size_t(width) * size_t(height) * 3);
        if (!in || !in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, back.data()) || in->has_error())
            why = "the written file does not read back (disk full?)";
        if (in) in->close();
    }
    return one_line(why);
}

const OiioPlugin kPlugin = [] {
    OiioPlugin p;
    p.abi = kOiioPluginAbi;
    p.oiio_version = OIIO_VERSION_STRING;
    p.open = &open_image;
    p.color_tag = &color_tag;
    p.write_png8 = &write_png8;
    return p;
}();

}  // namespace
}  // namespace skinspace

extern "C" __attribute__((visibility("default"))) const skinspace::OiioPlugin* skinspace_oiio_plugin() {
    return &skinspace::kPlugin;
}
