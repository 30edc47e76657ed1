#include "image/exr_layers.h"
#include "core/input_limits.h"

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
#include <ImfFloatAttribute.h>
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
    Imf::Chromaticities chroma;  // Rec.709 primaries, D65 white unless given
    if (options.chromaticities.size() == 8) {
        const auto& c = options.chromaticities;
        chroma = Imf::Chromaticities({c[0], c[1]}, {c[2], c[3]}, {c[4], c[5]}, {c[6], c[7]});
    }
    Imf::addChromaticities(header, chroma);
    header.insert("colorSpace", Imf::StringAttribute(options.color_space));
    for (const auto& [k, v] : options.attributes) header.insert(k, Imf::StringAttribute(v));
    for (const auto& [k, v] : options.float_attributes) header.insert(k, Imf::FloatAttribute(v));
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

namespace {

// Bytes OpenEXR 3.1 reads for a value of a fixed-size attribute type (whatever the size field
// says); 0 for the types it reads by their size field (string, stringvector, floatvector,
// opaque ones) and for chlist / preview (handled by check_exr_header).
int fixed_attribute_size(const std::string& t) {
    static const std::pair<const char*, int> kSizes[] = {
        {"box2i", 16}, {"box2f", 16}, {"chromaticities", 32}, {"compression", 1}, {"double", 8}, {"envmap", 1},
        {"float", 4}, {"int", 4}, {"keycode", 28}, {"lineOrder", 1}, {"m33f", 36}, {"m33d", 72}, {"m44f", 64},
        {"m44d", 128}, {"rational", 8}, {"tiledesc", 9}, {"timecode", 8}, {"v2i", 8}, {"v2f", 8}, {"v2d", 16},
        {"v3i", 12}, {"v3f", 12}, {"v3d", 24}, {"deepImageState", 1}};
    for (const auto& [name, bytes] : kSizes)
        if (t == name) return bytes;
    return 0;
}

// Walks the attribute list of an EXR file's header(s) before OpenEXR sees it, and refuses one
// whose declared sizes cannot fit in the file. OpenEXR 3.1 allocates what an attribute or a
// data window declares before reading it, so a 4 KB file can ask for gigabytes (found by the
// image_input fuzz target: an opaque attribute of 1.8 GB); a real file always holds what its
// header declares. Layout: magic, version (bit 12: multi-part), then per header
// `name\0 type\0 int32 size, value` until an empty name; a multi-part file ends its list of
// headers with one more empty name.
void check_exr_header(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
    const long long file_size = in.tellg();
    in.seekg(0);
    auto fail = [&](const std::string& why) {
        throw std::runtime_error("'" + path + "' is a damaged or truncated EXR: " + why);
    };
    unsigned char head[8];
    if (!in.read(reinterpret_cast<char*>(head), 8)) fail("shorter than its 8-byte preamble");
    const uint32_t version = uint32_t(head[4]) | uint32_t(head[5]) << 8 | uint32_t(head[6]) << 16 | uint32_t(head[7]) << 24;
    const bool multipart = version & 0x1000;
    auto read_string = [&](std::string& out) {
        out.clear();
        for (char c; in.get(c);) {
            if (c == '\0') return true;
            if (out.size() >= 255) fail("an attribute name or type longer than 255 bytes");
            out += c;
        }
        return false;
    };
    constexpr int kMaxAttributes = 4096, kMaxParts = 4096;
    for (int part = 0; part < kMaxParts; ++part) {
        std::string name, type;
        int attributes = 0;
        long long data_lines = 0, data_width = 0, channel_count = 0;
        for (;; ++attributes) {
            if (!read_string(name)) fail("the header ends before its terminator");
            if (name.empty()) break;
            if (attributes >= kMaxAttributes) fail("more than " + std::to_string(kMaxAttributes) + " attributes");
            if (!read_string(type)) fail("attribute '" + name + "' has no type");
            unsigned char sz[4];
            if (!in.read(reinterpret_cast<char*>(sz), 4)) fail("attribute '" + name + "' has no size");
            const int32_t size = int32_t(uint32_t(sz[0]) | uint32_t(sz[1]) << 8 | uint32_t(sz[2]) << 16 | uint32_t(sz[3]) << 24);
            const long long pos = in.tellg();
            const long long remain = file_size - pos;
            if (size < 0 || size > remain)
                fail("attribute '" + name + "' (" + type + ") declares " + std::to_string(size) + " bytes but " +
                     std::to_string(remain) + " remain in the file");
            // Consume the value as OpenEXR's reader does (it trusts the type, not `size`, for
            // the types below), so the next attribute is found where OpenEXR will look for it.
            const int fixed = fixed_attribute_size(type);
            if (type == "chlist") {
                // Entries `name\0` + 16 bytes until an empty name.
                std::string ch;
                for (int c = 0;; ++c) {
                    if (c > kMaxAttributes) fail("a channel list of more than " + std::to_string(kMaxAttributes) + " channels");
                    if (!read_string(ch)) fail("the channel list ends early");
                    if (ch.empty()) break;
                    ++channel_count;
                    in.seekg(16, std::ios::cur);
                }
            } else if (type == "preview") {
                unsigned char wh[8];
                if (!in.read(reinterpret_cast<char*>(wh), 8)) fail("the preview image ends early");
                const long long w = int32_t(uint32_t(wh[0]) | uint32_t(wh[1]) << 8 | uint32_t(wh[2]) << 16 | uint32_t(wh[3]) << 24);
                const long long h = int32_t(uint32_t(wh[4]) | uint32_t(wh[5]) << 8 | uint32_t(wh[6]) << 16 | uint32_t(wh[7]) << 24);
                if (w < 0 || h < 0 || (w > 0 && h > (remain - 8) / 4 / w))
                    fail("a preview image of " + std::to_string(w) + " x " + std::to_string(h) +
                         " pixels does not fit in the file");
                in.seekg(4 * w * h, std::ios::cur);
            } else if (type == "box2i" && name == "dataWindow") {
                unsigned char b[16];
                if (!in.read(reinterpret_cast<char*>(b), 16)) fail("the data window ends early");
                auto i32 = [&b](int k) {
                    return int32_t(uint32_t(b[4 * k]) | uint32_t(b[4 * k + 1]) << 8 | uint32_t(b[4 * k + 2]) << 16 |
                                   uint32_t(b[4 * k + 3]) << 24);
                };
                data_width = (long long)i32(2) - (long long)i32(0) + 1;
                data_lines = (long long)i32(3) - (long long)i32(1) + 1;
            } else if (fixed > 0) {
                in.seekg(fixed, std::ios::cur);
            } else {
                in.seekg(size, std::ios::cur);  // string, vectors, opaque: exactly `size` bytes
            }
            if (!in) fail("attribute '" + name + "' runs past the end of the file");
        }
        // The chunk offset table holds >= 1 entry (8 bytes) per 256 scan lines (the largest
        // block of any compression) or per tile row: a file smaller than that is truncated.
        if (data_lines > 0 && (data_lines / 256) * 8 > file_size)
            fail("its data window has " + std::to_string(data_lines) + " lines, more than a " +
                 std::to_string(file_size) + "-byte file can index");
        // Limits of this tool, far beyond any face texture, that keep OpenEXR's per-chunk buffers
        // (width x channels x up to 256 lines) bounded: the fuzz target found a 1.5 KB file whose
        // data window made OpenEXR allocate 1.1 GB for one line buffer.
        constexpr long long kMaxSide = 65536, kMaxLineSamples = 1 << 19;
        if (data_width > kMaxSide || data_lines > kMaxSide)
            fail("its data window is " + std::to_string(data_width) + " x " + std::to_string(data_lines) +
                 " pixels; skinspace reads images of up to " + std::to_string(kMaxSide) + " pixels a side");
        if (data_width * std::max(channel_count, 1LL) > kMaxLineSamples)
            fail("a scan line of " + std::to_string(data_width) + " pixels x " + std::to_string(channel_count) +
                 " channels exceeds " + std::to_string(kMaxLineSamples) + " samples; split the channels into fewer or use a narrower image");
        if (!multipart) return;
        // Multi-part: an empty header (a lone terminator) ends the list.
        const int next = in.peek();
        if (next == std::char_traits<char>::eof()) fail("the list of part headers is not terminated");
        if (next == 0) return;
    }
    fail("more than " + std::to_string(kMaxParts) + " parts");
}

}  // namespace

LayeredExrReader::LayeredExrReader(const std::string& path) : m_impl(std::make_unique<Impl>()), m_path(path) {
    check_input_file(path, InputKind::image);  // regular, bounded: a FIFO or /dev/zero is refused
    if (!is_exr_file(path)) throw std::runtime_error("'" + path + "' is not an OpenEXR file (wrong magic number)");
    check_exr_header(path);
    try {
        m_impl->file = std::make_unique<Imf::InputFile>(path.c_str(), Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot read '" + path + "': " + e.what() + " (truncated or damaged EXR?)");
    }
    const Imf::Header& h = m_impl->file->header();
    m_data = from_box(h.dataWindow());
    m_display = from_box(h.displayWindow());
    check_image_dimensions(path, m_data.width(), m_data.height());  // before any pixel buffer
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

std::optional<float> LayeredExrReader::float_attribute(const std::string& name) const {
    const auto* a = m_impl->file->header().findTypedAttribute<Imf::FloatAttribute>(name);
    if (!a) return std::nullopt;
    return a->value();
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
