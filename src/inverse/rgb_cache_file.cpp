// RgbCache::save / load: the cache file (format in rgb_cache.h).
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/huge_pages.h"
#include "core/input_limits.h"
#include "inverse/rgb_cache.h"

namespace skinspace {

namespace {

constexpr char kMagic[8] = {'S', 'K', 'R', 'G', 'B', 'C', 'C', 'H'};

}  // namespace

void RgbCache::save(const std::string& path) const {
    BinaryWriter w;
    w.put_bytes(kMagic, sizeof kMagic);
    w.put(uint32_t(kRgbCacheFormatVersion));
    w.put(uint32_t(sizeof(float)));
    w.put(uint32_t(sizeof(double)));
    w.put(uint32_t(Slot::stride));
    w.put(uint32_t(AuxSlot::stride));
    w.put(int32_t(m_n));
    for (int k = 0; k < 3; ++k) w.put(m_min[k]);
    for (int k = 0; k < 3; ++k) w.put(m_step[k]);
    w.put(m_min_occlusion);
    w.put(m_in_gamut_de00);
    for (Warp x : m_warp) w.put(uint8_t(x));
    w.put(m_table_id);
    w.put(m_inverse_id);
    w.put(uint32_t(m_table_created.size()));
    w.put_bytes(m_table_created.data(), m_table_created.size());
    w.put(uint64_t(m_x.size()));
    w.put(uint64_t(m_aux.size()));
    w.put_bytes(m_x.data(), m_x.size() * sizeof(float));
    w.put_bytes(m_aux.data(), m_aux.size() * sizeof(float));
    w.put_checksum();
    write_file_atomically(path, w.bytes());
}

namespace {

// What every message about an unusable cache ends with.
constexpr const char* kRebuild = "; rebuild it with `skinspace build-cache`";

// The one message of a checksum mismatch, whichever reader found it.
std::runtime_error checksum_mismatch(const std::string& path) {
    return std::runtime_error(path + ": RGB cache checksum mismatch (file corrupt or truncated)" + kRebuild);
}

// Reads n bytes at the file's offset; false on a short read or an error.
bool read_exactly(std::FILE* f, void* p, size_t n) { return n == 0 || std::fread(p, 1, n, f) == n; }

}  // namespace

// The header fields after the magic and version (type sizes, lattice, identities, data sizes)
// into c; nx, na: the float counts of m_x and m_aux. Throws (BinaryReader, or naming the file)
// for a field this build cannot use; the callers have checked the magic and version.
void RgbCache::read_header(BinaryReader& r, const std::string& path, RgbCache& c, uint64_t& nx, uint64_t& na) {
    const std::string rebuild = kRebuild;
    uint32_t fs = r.get<uint32_t>(), ds = r.get<uint32_t>(), stride = r.get<uint32_t>(), aux = r.get<uint32_t>();
    if (fs != sizeof(float) || ds != sizeof(double) || stride != uint32_t(Slot::stride) || aux != uint32_t(AuxSlot::stride))
        throw std::runtime_error(path + ": RGB cache type sizes (float " + std::to_string(fs) + ", double " +
                                 std::to_string(ds) + ", stride " + std::to_string(stride) + ", aux " +
                                 std::to_string(aux) + ") do not match this build" + rebuild);
    c.m_n = r.get<int32_t>();
    for (int k = 0; k < 3; ++k) c.m_min[k] = r.get<double>();
    for (int k = 0; k < 3; ++k) c.m_step[k] = r.get<double>();
    c.m_min_occlusion = r.get<double>();
    c.m_in_gamut_de00 = r.get<double>();
    for (Warp& x : c.m_warp) x = Warp(r.get<uint8_t>());
    c.m_table_id = r.get<uint64_t>();
    c.m_inverse_id = r.get<uint64_t>();
    c.m_table_created.resize(r.get<uint32_t>());
    r.get_bytes(c.m_table_created.data(), c.m_table_created.size());
    nx = r.get<uint64_t>();
    na = r.get<uint64_t>();
    const uint64_t pts = uint64_t(c.m_n) * uint64_t(c.m_n) * uint64_t(c.m_n);
    if (c.m_n < 4 || c.m_n > 512 || nx != pts * Slot::stride || na != pts * AuxSlot::stride)
        throw std::runtime_error(path + ": inconsistent RGB cache lattice (resolution " + std::to_string(c.m_n) + ")" +
                                 rebuild);
}

// The whole file in one buffer, checked in the order the format's errors are reported: magic,
// version, truncation, checksum, then the header's fields. Used for any file load_direct
// cannot take, so that a damaged cache gets the same message as ever.
RgbCache RgbCache::load_buffered(const std::string& path) {
    const std::string s = read_input_binary(path, InputKind::cache);  // bounded (core/input_limits.h)
    const std::string rebuild = kRebuild;
    if (s.size() < sizeof kMagic || std::memcmp(s.data(), kMagic, sizeof kMagic) != 0)
        throw std::runtime_error(path + ": not a skinspace RGB cache (bad magic)" + rebuild);
    BinaryReader r(s, s.size(), path, "skinspace RGB cache", rebuild);
    char magic[8];
    r.get_bytes(magic, 8);
    uint32_t version = r.get<uint32_t>();
    if (version != uint32_t(kRgbCacheFormatVersion))
        throw std::runtime_error(path + ": RGB cache format version " + std::to_string(version) +
                                 ", this library reads version " + std::to_string(kRgbCacheFormatVersion) + rebuild);
    if (s.size() < r.pos() + sizeof(uint64_t))
        throw std::runtime_error(path + ": truncated RGB cache" + rebuild);
    if (!binary_checksum_ok(s)) throw checksum_mismatch(path);
    RgbCache c;
    uint64_t nx = 0, na = 0;
    read_header(r, path, c, nx, na);
    c.m_x.resize(nx);
    c.m_aux.resize(na);
    r.get_bytes(c.m_x.data(), nx * sizeof(float));
    r.get_bytes(c.m_aux.data(), na * sizeof(float));
    return c;
}

// A well-formed file read straight into m_x and m_aux, checksummed on the way: one copy of the
// data in memory instead of two (the buffer and the arrays; 15.7 MB for lut/default.h5.cache).
// Returns false, having thrown nothing, for any file that is not well formed (bad magic or
// version, a header this build cannot use, sizes that do not add up, a read error): load()
// then reads it with load_buffered, which names the problem. Throws only the checksum mismatch
// of a well-formed file, the error load_buffered would report first for it.
bool RgbCache::load_direct(const std::string& path, uint64_t file_bytes, RgbCache& c) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) return false;
    // The header is ~150 bytes (the created_utc string is ~20); a longer one goes the buffered way.
    std::string head(size_t(std::min<uint64_t>(file_bytes, 1 << 16)), '\0');
    if (!read_exactly(f.get(), head.data(), head.size())) return false;
    if (head.size() < sizeof kMagic + sizeof(uint32_t) || std::memcmp(head.data(), kMagic, sizeof kMagic) != 0)
        return false;
    uint64_t nx = 0, na = 0;
    size_t header_bytes = 0;
    try {
        BinaryReader r(head, head.size(), path, "skinspace RGB cache", "");
        char magic[8];
        r.get_bytes(magic, 8);
        if (r.get<uint32_t>() != uint32_t(kRgbCacheFormatVersion)) return false;
        read_header(r, path, c, nx, na);
        header_bytes = r.pos();
    } catch (const std::runtime_error&) {
        return false;
    }
    const uint64_t data_bytes = (nx + na) * sizeof(float);
    if (header_bytes + data_bytes + sizeof(uint64_t) > file_bytes) return false;
    resize_on_huge_pages(c.m_x, nx);  // core/huge_pages.h: fewer page faults
    resize_on_huge_pages(c.m_aux, na);
    if (std::fseek(f.get(), long(header_bytes), SEEK_SET) != 0 || !read_exactly(f.get(), c.m_x.data(), nx * sizeof(float)) ||
        !read_exactly(f.get(), c.m_aux.data(), na * sizeof(float)))
        return false;
    uint64_t h = fnv1a64(head.data(), header_bytes);
    h = fnv1a64(c.m_x.data(), nx * sizeof(float), h);
    h = fnv1a64(c.m_aux.data(), na * sizeof(float), h);
    // Bytes between the data and the checksum (none in a file save() wrote) count too.
    char buf[1 << 16];
    for (uint64_t left = file_bytes - sizeof(uint64_t) - header_bytes - data_bytes; left > 0;) {
        const size_t k = size_t(std::min<uint64_t>(left, sizeof buf));
        if (!read_exactly(f.get(), buf, k)) return false;
        h = fnv1a64(buf, k, h);
        left -= k;
    }
    uint64_t stored = 0;
    if (!read_exactly(f.get(), &stored, sizeof stored)) return false;
    if (stored != h) throw checksum_mismatch(path);
    return true;
}

RgbCache RgbCache::load(const std::string& path, const SkinTable& table, const InverseMap* inverse) {
    if (::access(path.c_str(), R_OK) != 0) throw std::runtime_error(path + ": cannot open the RGB cache; build it with `skinspace build-cache`");
    check_input_file(path, InputKind::cache);  // bounded, regular (core/input_limits.h)
    std::error_code ec;
    const uint64_t file_bytes = std::filesystem::file_size(path, ec);
    RgbCache c;
    if (ec || !load_direct(path, file_bytes, c)) c = load_buffered(path);
    const std::string rebuild = kRebuild;
    const uint64_t id = table_identity(table);
    if (id != c.m_table_id)
        throw std::runtime_error(path + ": this RGB cache was built from another table (cache: table id " +
                                 hex64(c.m_table_id) + ", created " + c.m_table_created + "; given table: id " +
                                 hex64(id) + ", created " + table.provenance.created_utc +
                                 "); rebuild it with `skinspace build-cache --table TABLE`");
    for (int d = 0; d < kParamCount; ++d)
        if (c.m_warp[d] != table.grid.axes[d].warp)
            throw std::runtime_error(path + ": RGB cache warps differ from the table's" + rebuild);
    if (inverse && inverse->identity() != c.m_inverse_id)
        throw std::runtime_error(path + ": this RGB cache was solved by another inverse (cache: inverse id " +
                                 hex64(c.m_inverse_id) + ", this one: " + hex64(inverse->identity()) +
                                 ", e.g. an older skinspace or other fit options)" + rebuild);
    c.init_derived();
    return c;
}

}  // namespace skinspace
