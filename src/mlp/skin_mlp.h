#pragma once
// SkinMlp: the compact network pair beside the table maps (issue 5), inference in float with
// Eigen only (training: train_mlp.h).
//   encoder  linear sRGB -> 5 warped parameters u + ln occlusion (3 -> hidden -> 6, tanh),
//            outputs sigmoid-bounded into the table's box [u_min, u_max] and [ln o_min, 0];
//   decoder  u -> ln rgb of the albedo + the table's PCA coefficients of ln R
//            (5 -> hidden -> 3 + C, tanh), so spectrum = exp(mean_ln_r + coef . basis).
// Coordinates and losses: mlp_loss.h. Architecture, data, timings, accuracy: lut/README.md.
//
// Bad input: a non-finite channel gives the centre of typical skin (InverseMap's convention),
// o = 1, flagged invalid; channels <= 0 are floored at 1e-6 (the result is clamped by the
// sigmoid into the box, so every output is inside the table's ranges).
//
// Weights file (`<table stem>_mlp.bin`, mlp_path_for): little-endian binary, magic "SKMLPWTS",
// format version, sizeof(float) / sizeof(double), the table identity (table/table_identity.h) and its created_utc, the two nets (sizes and float parameters), the scaling,
// warps, the PCA basis and mean, provenance (seed, training seconds, options), then an FNV-1a 64
// checksum of all preceding bytes. Written atomically. load() refuses a wrong magic, version,
// sizes, checksum or truncation, and (with a table) weights trained on another table, each with
// a message naming the file and what to do.
//
// Thread-safety: immutable after load / training; const methods are safe concurrently. The
// batch calls run OpenMP over blocks of colours.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "forward/forward_map.h"
#include "mlp/dense_net.h"
#include "mlp/mlp_loss.h"

namespace skinspace {

constexpr int kMlpFormatVersion = 1;

// "<dir>/<stem>_mlp.bin" for "<dir>/<stem>.h5" (lut/default.h5 -> lut/default_mlp.bin).
std::string mlp_path_for(const std::string& table_path);

struct MlpProvenance {
    uint64_t seed = 0;
    double train_seconds = 0;
    std::string options;  // the training options, one "key = value" a line
    std::string code_version, created_utc;
};

class SkinMlp {
public:
    DenseNet<float> encoder, decoder;
    MlpScaling scaling;
    std::array<Warp, kParamCount> warp{};
    uint64_t table_id = 0;
    std::string table_created;
    std::vector<double> wavelengths_nm;
    std::vector<float> mean_ln_r, basis;  // W; C x W (the table's PCA)
    MlpProvenance provenance;
    // Answer for invalid input (natural units): the centre of typical skin, as the table
    // inverse's prior gives.
    ParamArray invalid_params = kTypicalSkinCenter;

    int components() const { return int(mean_ln_r.empty() ? 0 : basis.size() / mean_ln_r.size()); }

    // rgb: n x 3 linear sRGB -> fit: n x 6 (warped u, then ln o). valid (n flags, may be null):
    // false for a non-finite input.
    void encode(const float* rgb, size_t n, float* fit, bool* valid = nullptr) const;
    // Natural-unit parameters and occlusion of n colours (the encoder, warped back); invalid
    // input gets invalid_params and o = 1. valid (may be null) as encode(). The residual is
    // the caller's: mlp_invert (inverse/mlp_invert.h) measures it through the forward map.
    void estimate(const float* rgb, size_t n, SkinParams* params, double* occlusion, bool* valid = nullptr) const;
    // u: n x 5 warped -> ln_rgb: n x 3 (albedo, o = 1); spectra (n x W, may be null): R.
    void decode(const float* u, size_t n, float* ln_rgb, float* spectra = nullptr) const;
    // The same from natural-unit parameters (clamped into the box).
    void decode_params(const SkinParams* p, size_t n, float* ln_rgb, float* spectra = nullptr) const;

    void save(const std::string& path) const;  // atomic; throws std::runtime_error naming the path
    // Throws std::runtime_error naming the path (see above). With `table`, also refuses weights
    // trained on another table ("retrain with `skinspace train-mlp --table ...`").
    static SkinMlp load(const std::string& path, const SkinTable* table = nullptr);
};

}  // namespace skinspace
