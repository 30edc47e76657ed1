#include "bake/checkpoint.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/checksum.h"

namespace skinspace {
namespace {

constexpr char kMagic[8] = {'S', 'K', 'S', 'P', 'W', 'L', '0', '1'};

template <class T> void put(std::string& s, const T& v) { s.append(reinterpret_cast<const char*>(&v), sizeof v); }
template <class T> T get(const std::string& s, size_t& pos, const std::string& where) {
    if (pos + sizeof(T) > s.size()) throw std::runtime_error(where + ": record is truncated");
    T v;
    std::memcpy(&v, s.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
}

}  // namespace

std::string serialize_record(const WavelengthRecord& r) {
    std::string s(kMagic, 8);
    put(s, r.identity);
    put(s, r.index);
    put(s, r.wavelength_nm);
    put(s, r.walks_capped);
    put(s, r.cap_bias_bound);
    put(s, r.scatter_events);
    put(s, r.wall_time_s);
    uint64_t n = r.reflectance.size();
    put(s, n);
    s.append(reinterpret_cast<const char*>(r.reflectance.data()), n * sizeof(float));
    s.append(reinterpret_cast<const char*>(r.stderr_.data()), n * sizeof(float));
    put(s, fnv1a64(s));
    return s;
}

WavelengthRecord parse_record(const std::string& s, size_t& pos, const std::string& where) {
    size_t start = pos;
    if (pos + 8 > s.size() || std::memcmp(s.data() + pos, kMagic, 8) != 0)
        throw std::runtime_error(where + ": not a skinspace wavelength record (bad magic)");
    pos += 8;
    WavelengthRecord r;
    r.identity = get<uint64_t>(s, pos, where);
    r.index = get<uint32_t>(s, pos, where);
    r.wavelength_nm = get<double>(s, pos, where);
    r.walks_capped = get<uint64_t>(s, pos, where);
    r.cap_bias_bound = get<double>(s, pos, where);
    r.scatter_events = get<uint64_t>(s, pos, where);
    r.wall_time_s = get<double>(s, pos, where);
    uint64_t n = get<uint64_t>(s, pos, where);
    if (n > (1ull << 32) || pos + 2 * n * sizeof(float) + 8 > s.size())
        throw std::runtime_error(where + ": record is truncated");
    r.reflectance.resize(n);
    r.stderr_.resize(n);
    std::memcpy(r.reflectance.data(), s.data() + pos, n * sizeof(float));
    pos += n * sizeof(float);
    std::memcpy(r.stderr_.data(), s.data() + pos, n * sizeof(float));
    pos += n * sizeof(float);
    uint64_t want = fnv1a64(s.data() + start, pos - start);
    if (get<uint64_t>(s, pos, where) != want)
        throw std::runtime_error(where + ": record checksum mismatch (corrupt)");
    return r;
}

void write_checkpoint(const std::string& path, const WavelengthRecord& r) {
    write_file_atomically(path, serialize_record(r));
}

bool read_checkpoint(const std::string& path, uint64_t identity, size_t nodes, WavelengthRecord& r,
                     std::string* why) {
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        if (why) *why = "missing";
        return false;
    }
    std::ostringstream ss;
    ss << f.rdbuf();
    std::string data = ss.str();
    try {
        size_t pos = 0;
        r = parse_record(data, pos, path);
        if (pos != data.size()) throw std::runtime_error(path + ": trailing bytes");
    } catch (const std::exception& e) {
        if (why) *why = e.what();
        return false;
    }
    if (r.identity != identity || r.reflectance.size() != nodes) {
        if (why) *why = path + ": made under another config (identity or grid differs)";
        return false;
    }
    return true;
}

}  // namespace skinspace
