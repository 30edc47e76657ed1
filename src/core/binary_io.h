#pragma once
// Little-endian binary files of skinspace (the RGB cache, the MLP weights): a writer that
// appends plain values, strings and arrays to a buffer and closes it with an FNV-1a 64
// checksum of everything before it, and a bounds-checked reader over a loaded buffer.
// Layout of a value: its bytes as in memory (the formats record sizeof(float) / sizeof(double)
// and are read only by builds that agree); a string or array: uint64 count, then the items.
// A reader never reads past `end`; a short or implausible field throws std::runtime_error
// "PATH: not a valid KIND (WHAT)REMEDY", naming the file and what to do.
// Not thread-safe (one owner each); header-only.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/checksum.h"

namespace skinspace {

class BinaryWriter {
public:
    template <typename T>
    void put(const T& v) {
        m_buf.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void put_bytes(const void* p, size_t n) { m_buf.append(static_cast<const char*>(p), n); }
    void put_str(const std::string& s) {
        put<uint64_t>(s.size());
        m_buf += s;
    }
    template <typename T>
    void put_vec(const std::vector<T>& v) {
        put<uint64_t>(v.size());
        put_bytes(v.data(), v.size() * sizeof(T));
    }
    // Appends the checksum of all bytes so far; the buffer is then complete.
    void put_checksum() { put(fnv1a64(m_buf.data(), m_buf.size())); }
    const std::string& bytes() const { return m_buf; }

private:
    std::string m_buf;
};

class BinaryReader {
public:
    // Reads buf[0, end). kind: "RGB cache"; remedy: "; rebuild it with `skinspace build-cache`".
    BinaryReader(const std::string& buf, size_t end, std::string path, std::string kind, std::string remedy)
        : m_buf(buf), m_end(std::min(end, buf.size())), m_path(std::move(path)), m_kind(std::move(kind)),
          m_remedy(std::move(remedy)) {}
    template <typename T>
    T get() {
        T v;
        get_bytes(&v, sizeof v);
        return v;
    }
    void get_bytes(void* p, size_t n) {
        need(n);
        std::memcpy(p, m_buf.data() + m_pos, n);
        m_pos += n;
    }
    std::string get_str(uint64_t max_size = 1u << 20) {
        const uint64_t n = get<uint64_t>();
        if (n > max_size) fail("a string of " + std::to_string(n) + " bytes is implausible");
        need(n);
        std::string s = m_buf.substr(m_pos, size_t(n));
        m_pos += size_t(n);
        return s;
    }
    template <typename T>
    std::vector<T> get_vec(uint64_t max_count = 1u << 26) {
        const uint64_t n = get<uint64_t>();
        if (n > max_count) fail("array of " + std::to_string(n) + " entries is implausible");
        std::vector<T> v(static_cast<size_t>(n));
        get_bytes(v.data(), size_t(n) * sizeof(T));
        return v;
    }
    size_t pos() const { return m_pos; }
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error(m_path + ": not a valid " + m_kind + " (" + what + ")" + m_remedy);
    }

private:
    void need(uint64_t n) const {
        if (n > m_end - m_pos)
            fail("truncated: need " + std::to_string(m_pos + n) + " bytes, have " + std::to_string(m_end));
    }
    const std::string& m_buf;
    size_t m_end, m_pos = 0;
    std::string m_path, m_kind, m_remedy;
};

// The checksum a BinaryWriter appended: true when the last 8 bytes of `buf` are the FNV-1a 64
// of the bytes before them.
inline bool binary_checksum_ok(const std::string& buf) {
    if (buf.size() < sizeof(uint64_t)) return false;
    uint64_t stored;
    std::memcpy(&stored, buf.data() + buf.size() - sizeof stored, sizeof stored);
    return fnv1a64(buf.data(), buf.size() - sizeof stored) == stored;
}

}  // namespace skinspace
