#include "image/exr_layers.h"

#include <algorithm>
#include <cerrno>
#include <cpuid.h>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfChromaticities.h>
#include <ImfChromaticitiesAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <half.h>
#include <immintrin.h>

#include "core/atomic_file.h"

namespace skinspace {

void set_exr_threads(int threads) { Imf::setGlobalThreadCount(std::max(0, threads)); }

namespace {

// float -> half, round to nearest even (as Imath's half(float)): with F16C where the CPU has it
// (8 at a time, ~10x the scalar constructor), else Imath. Same bits either way
// (tests/image/exr_layers_test.cpp).
__attribute__((target("avx,f16c"))) void to_half_f16c(const float* in, half* out, size_t n) {
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                         _mm256_cvtps_ph(_mm256_loadu_ps(in + i), _MM_FROUND_TO_NEAREST_INT));
    for (; i < n; ++i) out[i] = half(in[i]);
}

// CPUID leaf 1 ECX: F16C (bit 29) and AVX (bit 28), with OSXSAVE (bit 27) and the OS saving the
// YMM state (XCR0 bits 1-2). By hand because clang 14 (the fuzz build) does not know "f16c" in
// __builtin_cpu_supports.
bool cpu_has_f16c() {
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
    constexpr unsigned kOsxsave = 1u << 27, kAvx = 1u << 28, kF16c = 1u << 29;
    if ((c & (kOsxsave | kAvx | kF16c)) != (kOsxsave | kAvx | kF16c)) return false;
    unsigned lo = 0, hi = 0;
    __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    return (lo & 6u) == 6u;
}

}  // namespace

void floats_to_half(const float* in, half* out, size_t n) {
    static const bool f16c = cpu_has_f16c();
    if (f16c) {
        to_half_f16c(in, out, n);
        return;
    }
    for (size_t i = 0; i < n; ++i) out[i] = half(in[i]);
}

namespace {

Imf::Compression parse_compression(const std::string& name) {
    if (name == "none") return Imf::NO_COMPRESSION;
    if (name == "rle") return Imf::RLE_COMPRESSION;
    if (name == "zips") return Imf::ZIPS_COMPRESSION;
    if (name == "zip") return Imf::ZIP_COMPRESSION;
    if (name == "piz") return Imf::PIZ_COMPRESSION;
    throw std::invalid_argument("EXR compression '" + name +
                                "' is not one of the lossless ones: none, rle, zips, zip, piz");
}

Imath::Box2i to_box(const ExrWindow& w) { return Imath::Box2i(Imath::V2i(w.min_x, w.min_y), Imath::V2i(w.max_x, w.max_y)); }
ExrWindow from_box(const Imath::Box2i& b) { return {b.min.x, b.min.y, b.max.x, b.max.y}; }

}  // namespace

struct LayeredExrWriter::Impl {
    explicit Impl(const std::string& p) : path(p), out(p) {}
    std::string path;
    AtomicOutput out;
    ExrWindow window;
    std::unique_ptr<Imf::OutputFile> file;
    std::vector<half> half_buffer;
};

LayeredExrWriter::LayeredExrWriter(const std::string& path, const ExrWindow& data_window,
                                   std::vector<ExrChannelSpec> channels, const ExrWriteOptions& options)
    : m_channels(std::move(channels)) {
    if (data_window.width() <= 0 || data_window.height() <= 0)
        throw std::invalid_argument("cannot write '" + path + "': the image is empty (" +
                                    std::to_string(data_window.width()) + " x " +
                                    std::to_string(data_window.height()) + " pixels)");
    if (m_channels.empty()) throw std::invalid_argument("cannot write '" + path + "': no channels");
    m_impl = std::make_unique<Impl>(path);
    m_impl->window = data_window;
    Imf::Header header;
    header.dataWindow() = to_box(data_window);
    header.displayWindow() = to_box(options.display_window.width() > 0 ? options.display_window : data_window);
    header.compression() = parse_compression(options.compression);
    header.zipCompressionLevel() = std::clamp(options.zip_level, 1, 9);
    for (const auto& c : m_channels) header.channels().insert(c.name, Imf::Channel(c.half ? Imf::HALF : Imf::FLOAT));
    Imf::addChromaticities(header, Imf::Chromaticities());  // Rec.709 primaries, D65 white
    header.insert("colorSpace", Imf::StringAttribute(options.color_space));
    for (const auto& [k, v] : options.attributes) header.insert(k, Imf::StringAttribute(v));
    try {
        m_impl->file = std::make_unique<Imf::OutputFile>(m_impl->out.temp_path().c_str(), header,
                                                         Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot write '" + path + "': " + e.what() +
                                 " (check that the directory exists and is writable)");
    }
}

LayeredExrWriter::~LayeredExrWriter() {
    if (!m_impl) return;
    try {
        m_impl->file.reset();  // closes; ~AtomicOutput then removes the uncommitted temporary
    } catch (...) {
    }
}

void LayeredExrWriter::write_rows(int rows, const std::vector<const float*>& planes) {
    const int width = m_impl->window.width();
    if (planes.size() != m_channels.size())
        throw std::invalid_argument("LayeredExrWriter: " + std::to_string(planes.size()) + " planes for " +
                                    std::to_string(m_channels.size()) + " channels");
    if (rows <= 0) return;
    if (m_next_row + rows > m_impl->window.height())
        throw std::invalid_argument("LayeredExrWriter: rows past the end of the image");
    const int y0 = m_impl->window.min_y + m_next_row;
    const size_t plane = size_t(rows) * size_t(width);
    size_t halves = 0;
    for (const auto& c : m_channels) halves += c.half ? plane : 0;
    m_impl->half_buffer.resize(halves);
    Imf::FrameBuffer fb;
    size_t h = 0;
    for (size_t c = 0; c < m_channels.size(); ++c) {
        // OpenEXR addresses pixel (x, y) at base + x * xStride + y * yStride, with absolute
        // coordinates, so the base points "before" the strip by its origin.
        const ptrdiff_t origin = ptrdiff_t(y0) * width + m_impl->window.min_x;
        if (m_channels[c].half) {
            half* dst = m_impl->half_buffer.data() + h;
            floats_to_half(planes[c], dst, plane);
            fb.insert(m_channels[c].name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(dst - origin), sizeof(half),
                                                     sizeof(half) * size_t(width)));
            h += plane;
        } else {
            fb.insert(m_channels[c].name,
                      Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(planes[c]) - origin),
                                 sizeof(float), sizeof(float) * size_t(width)));
        }
    }
    try {
        m_impl->file->setFrameBuffer(fb);
        m_impl->file->writePixels(rows);
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot write '" + m_impl->path + "': " + e.what() + " (disk full?)");
    }
    m_next_row += rows;
}

void LayeredExrWriter::commit() {
    if (m_next_row != m_impl->window.height())
        throw std::logic_error("LayeredExrWriter: commit after " + std::to_string(m_next_row) + " of " +
                               std::to_string(m_impl->window.height()) + " rows");
    try {
        m_impl->file.reset();  // writes the offset table and closes
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot write '" + m_impl->path + "': " + e.what() + " (disk full?)");
    }
    m_impl->out.commit();
}

struct LayeredExrReader::Impl {
    std::unique_ptr<Imf::InputFile> file;
};

LayeredExrReader::LayeredExrReader(const std::string& path) : m_impl(std::make_unique<Impl>()), m_path(path) {
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
    }
    if (!is_exr_file(path)) throw std::runtime_error("'" + path + "' is not an OpenEXR file (wrong magic number)");
    try {
        m_impl->file = std::make_unique<Imf::InputFile>(path.c_str(), Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot read '" + path + "': " + e.what() + " (truncated or damaged EXR?)");
    }
    const Imf::Header& h = m_impl->file->header();
    m_data = from_box(h.dataWindow());
    m_display = from_box(h.displayWindow());
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) m_names.push_back(it.name());
    if (m_data.width() <= 0 || m_data.height() <= 0)
        throw std::runtime_error("'" + path + "' has an empty data window");
}

LayeredExrReader::~LayeredExrReader() = default;

bool LayeredExrReader::has_channel(const std::string& name) const {
    return std::find(m_names.begin(), m_names.end(), name) != m_names.end();
}

bool LayeredExrReader::channel_is_half(const std::string& name) const {
    const Imf::Channel* c = m_impl->file->header().channels().findChannel(name);
    return c && c->type == Imf::HALF;
}

std::string LayeredExrReader::attribute(const std::string& name) const {
    const auto* a = m_impl->file->header().findTypedAttribute<Imf::StringAttribute>(name);
    return a ? a->value() : std::string();
}

std::map<std::string, std::string> LayeredExrReader::string_attributes() const {
    std::map<std::string, std::string> out;
    const Imf::Header& h = m_impl->file->header();
    for (auto it = h.begin(); it != h.end(); ++it)
        if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) out[it.name()] = s->value();
    return out;
}

void LayeredExrReader::read_rows(int row0, int rows, const std::vector<std::string>& names,
                                 const std::vector<float*>& planes) {
    if (names.size() != planes.size()) throw std::invalid_argument("LayeredExrReader: names and planes differ in size");
    if (row0 < 0 || rows <= 0 || row0 + rows > height())
        throw std::invalid_argument("LayeredExrReader: rows out of range");
    const int width = m_data.width();
    const int y0 = m_data.min_y + row0;
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < names.size(); ++c) {
        if (!has_channel(names[c])) {
            std::string list;
            for (const auto& n : m_names) list += (list.empty() ? "" : ", ") + n;
            throw std::runtime_error("'" + m_path + "' has no channel '" + names[c] + "' (it has: " + list + ")");
        }
        const ptrdiff_t origin = ptrdiff_t(y0) * width + m_data.min_x;
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes[c] - origin), sizeof(float),
                                       sizeof(float) * size_t(width)));
    }
    try {
        m_impl->file->setFrameBuffer(fb);
        m_impl->file->readPixels(y0, y0 + rows - 1);
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot read '" + m_path + "' rows " + std::to_string(row0) + ".." +
                                 std::to_string(row0 + rows - 1) + ": " + e.what() + " (truncated or damaged EXR?)");
    }
}

bool is_exr_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    unsigned char magic[4] = {};
    if (!f.read(reinterpret_cast<char*>(magic), 4)) return false;
    return magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
}

}  // namespace skinspace
