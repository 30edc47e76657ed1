#pragma once
// FNV-1a 64-bit: a fast, dependency-free checksum for table datasets and checkpoints.
// Not cryptographic: it detects corruption (bit flips, truncation), not tampering.
#include <cstddef>
#include <cstdint>
#include <string>

namespace skinspace {

constexpr uint64_t kFnvOffset = 1469598103934665603ull;

inline uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h = kFnvOffset) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

inline uint64_t fnv1a64(const std::string& s, uint64_t h = kFnvOffset) { return fnv1a64(s.data(), s.size(), h); }

std::string hex64(uint64_t v);  // 16 lowercase hex digits

}  // namespace skinspace
