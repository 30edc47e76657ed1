#pragma once
// The exact bits of an RGB float triple as a hash key: how the batch inverses find the
// distinct colours of a texture (a face has far fewer distinct colours than pixels) and invert
// each once. Bitwise equality: +0 and -0, or two NaN payloads, are different keys, which only
// costs a repeated inversion. Header-only; pure.
#include <cstdint>
#include <cstring>

namespace skinspace {

struct ColorKey {
    uint32_t c[3];
    static ColorKey of(const float* rgb) {
        ColorKey k;
        std::memcpy(k.c, rgb, sizeof k.c);
        return k;
    }
    bool operator==(const ColorKey& o) const { return c[0] == o.c[0] && c[1] == o.c[1] && c[2] == o.c[2]; }
};

// Multiply-xorshift mix of the three words (the splitmix64 constants).
struct ColorKeyHash {
    size_t operator()(const ColorKey& k) const {
        uint64_t h = k.c[0] * 0x9E3779B97F4A7C15ull;
        h ^= (h >> 29) + k.c[1] * 0xBF58476D1CE4E5B9ull;
        h ^= (h >> 31) + k.c[2] * 0x94D049BB133111EBull;
        return size_t(h ^ (h >> 32));
    }
};

}  // namespace skinspace
