#pragma once
// Random numbers for the Monte Carlo stage: xoshiro256+ (Blackman & Vigna 2018,
// https://prng.di.unimi.it/) seeded through splitmix64 from (seed, stream, batch).
//
// Determinism contract: the numbers a batch of walks sees depend only on
// (seed, stream, batch_index), never on which thread runs the batch or in what order, so every
// estimator gives bitwise-identical results for any thread count (see batching.h).
// `stream` separates independent runs that share a seed (white vs analog, one stream per
// wavelength, ...). An Rng object is not thread-safe; each batch owns its own.
#include <cstdint>

namespace skinspace::mc {

// splitmix64 step (Steele, Lea & Flood 2014): a bijective mixer; used to expand seeds.
inline uint64_t splitmix64(uint64_t& state) {
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

class Rng {
public:
    // Independent generator for one batch. The three keys are mixed one after another through
    // splitmix64 so that nearby keys (batch 0, 1, 2, ...) give unrelated states.
    Rng(uint64_t seed, uint64_t stream, uint64_t batch_index) {
        uint64_t h = seed;
        h = splitmix64(h) ^ stream;
        h = splitmix64(h) ^ batch_index;
        uint64_t sm = splitmix64(h);
        for (uint64_t& s : m_s) s = splitmix64(sm);
        // An all-zero state is the one fixed point of xoshiro; splitmix64 output of four
        // consecutive states cannot all be zero, but guard anyway (costs nothing).
        if ((m_s[0] | m_s[1] | m_s[2] | m_s[3]) == 0) m_s[0] = 1;
    }

    uint64_t next_u64() {
        const uint64_t result = m_s[0] + m_s[3];
        const uint64_t t = m_s[1] << 17;
        m_s[2] ^= m_s[0];
        m_s[3] ^= m_s[1];
        m_s[1] ^= m_s[2];
        m_s[0] ^= m_s[3];
        m_s[2] ^= t;
        m_s[3] = (m_s[3] << 45) | (m_s[3] >> 19);
        return result;
    }

    // The four state words (to run the same generator on a structure-of-arrays state).
    void state(uint64_t out[4]) const {
        for (int i = 0; i < 4; ++i) out[i] = m_s[i];
    }

    // Uniform in [0, 1) with 53 random bits (the low bits of xoshiro256+ are weak; they are
    // discarded by the shift).
    double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

    // Uniform in (0, 1]: safe argument for log().
    double uniform_open0() { return 1.0 - uniform(); }

private:
    uint64_t m_s[4];
};

}  // namespace skinspace::mc
