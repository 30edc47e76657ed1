#include "image/demo_face.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skinspace {

namespace {

uint32_t hash3(int x, int y, uint32_t seed) {
    uint32_t h = uint32_t(x) * 0x8da6b343u ^ uint32_t(y) * 0xd8163841u ^ seed * 0xcb1ab31fu;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return h;
}
float unit(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }

// Smooth value noise in [0, 1] at lattice scale `cells` across the unit square.
float value_noise(float x, float y, float cells, uint32_t seed) {
    const float fx = x * cells, fy = y * cells;
    const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
    float tx = fx - float(ix), ty = fy - float(iy);
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    const float a = unit(hash3(ix, iy, seed)), b = unit(hash3(ix + 1, iy, seed));
    const float c = unit(hash3(ix, iy + 1, seed)), d = unit(hash3(ix + 1, iy + 1, seed));
    return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}
float fbm(float x, float y, uint32_t seed) {
    return 0.6f * value_noise(x, y, 3, seed) + 0.3f * value_noise(x, y, 9, seed + 1) + 0.1f * value_noise(x, y, 27, seed + 2);
}

float gauss2(float dx, float dy, float r) { return std::exp(-(dx * dx + dy * dy) / (2 * r * r)); }
float smooth_step(float e0, float e1, float v) {
    const float t = std::clamp((v - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3 - 2 * t);
}

struct Spot {
    float x, y, r, amount;
};

// Spots binned on a kBins x kBins grid of the unit square, so a pixel visits only the spots
// that can reach it (the 4K bench input would otherwise cost 1500 spots a pixel).
class SpotGrid {
public:
    static constexpr int kBins = 64;
    SpotGrid(const std::vector<Spot>& spots, float reach, float aspect) : m_spots(spots), m_bins(kBins * kBins) {
        for (size_t i = 0; i < spots.size(); ++i) {
            const Spot& s = spots[i];
            const float rx = reach * s.r / aspect, ry = reach * s.r;
            for (int by = bin(s.y - ry); by <= bin(s.y + ry); ++by)
                for (int bx = bin(s.x - rx); bx <= bin(s.x + rx); ++bx) m_bins[size_t(by * kBins + bx)].push_back(i);
        }
    }
    template <class F>
    void visit(float x, float y, F&& f) const {
        for (size_t i : m_bins[size_t(bin(y) * kBins + bin(x))]) f(m_spots[i]);
    }

private:
    static int bin(float v) { return std::clamp(int(v * kBins), 0, kBins - 1); }
    std::vector<Spot> m_spots;
    std::vector<std::vector<size_t>> m_bins;
};

}  // namespace

FaceSkin face_skin_for_box(const std::array<double, kParamCount>& lo, const std::array<double, kParamCount>& hi,
                           double occlusion_base) {
    FaceSkin s;
    auto span = [&](int d) { return float(hi[size_t(d)] - lo[size_t(d)]); };
    s.eumelanin_lo = float(lo[1]), s.eumelanin_hi = float(hi[1]);
    s.eumelanin_base = s.eumelanin_lo + 0.25f * span(1), s.eumelanin_spread = 0.5f * span(1);
    s.oxygenation_lo = float(lo[3]), s.oxygenation_hi = float(hi[3]);
    s.oxygenation_base = s.oxygenation_lo + span(3) / 3, s.oxygenation_spread = span(3) / 3;
    s.thickness_lo_um = float(lo[4]), s.thickness_hi_um = float(hi[4]);
    s.thickness_base_um = s.thickness_lo_um + 0.2f * span(4), s.thickness_spread_um = 0.35f * span(4);
    s.occlusion_base = float(std::clamp(occlusion_base, 0.3, 1.0));
    return s;
}

FaceMaps synthesize_face(int width, int height, uint32_t seed, const FaceSkin& skin) {
    if (width < 8 || height < 8 || width > 65536 || height > 65536)
        throw std::invalid_argument("synthesize_face: size " + std::to_string(width) + " x " + std::to_string(height) +
                                    " is outside 8..65536 per side");
    FaceMaps f;
    f.width = width;
    f.height = height;
    const size_t n = size_t(width) * size_t(height);
    for (auto& p : f.params) p.resize(n);
    f.occlusion.resize(n);

    // Feature placement (normalised coordinates), seeded.
    std::vector<Spot> freckles, stubble;
    // Freckles: denser over the nose bridge and upper cheeks (a soft band around y = 0.46),
    // thinning out sideways; ~180 kept of 600 candidates.
    for (int i = 0; i < 600; ++i) {
        const float x = unit(hash3(i, 17, seed)), y = 0.30f + 0.30f * unit(hash3(i, 18, seed));
        const float density = std::exp(-std::pow((x - 0.5f) / 0.2f, 2.0f) - std::pow((y - 0.46f) / 0.06f, 2.0f));
        if (unit(hash3(i, 21, seed)) > density) continue;
        freckles.push_back({x, y, 0.003f + 0.005f * unit(hash3(i, 19, seed)), 0.03f + 0.05f * unit(hash3(i, 20, seed))});
    }
    // Stubble: a crescent along the jaw (between two ellipses around the mouth), fading in
    // towards the cheeks, never on the lips.
    for (int i = 0; i < 4000; ++i) {
        const float x = unit(hash3(i, 31, seed)), y = 0.62f + 0.38f * unit(hash3(i, 32, seed));
        const float outer = std::hypot((x - 0.5f) / 0.40f, (y - 0.62f) / 0.40f);
        const float inner = std::hypot((x - 0.5f) / 0.17f, (y - 0.80f) / 0.08f);
        const float fade = smooth_step(0.70f, 0.85f, y);
        if (outer > 1.0f || inner < 1.0f || unit(hash3(i, 34, seed)) > 0.6f * fade) continue;
        stubble.push_back({x, y, 0.0015f + 0.001f * unit(hash3(i, 33, seed)), 1});
    }
    const float aspect = float(width) / float(height);
    const SpotGrid freckle_grid(freckles, 4, aspect), stubble_grid(stubble, 3, aspect);

#pragma omp parallel for schedule(static)
    for (int py = 0; py < height; ++py) {
        const float y = (float(py) + 0.5f) / float(height);
        for (int px = 0; px < width; ++px) {
            const float x = (float(px) + 0.5f) / float(width);
            float melanin = 0.04f + 0.05f * fbm(x, y, seed + 10);
            float eumelanin = skin.eumelanin_base + skin.eumelanin_spread * fbm(x, y, seed + 20);
            float blood = 0.015f + 0.015f * fbm(x, y, seed + 30);
            float oxygenation = skin.oxygenation_base + skin.oxygenation_spread * fbm(x, y, seed + 40);
            float thickness = skin.thickness_base_um + skin.thickness_spread_um * fbm(x, y, seed + 50);
            const float o0 = skin.occlusion_base;
            float occlusion = o0;
            // Blush on both cheeks.
            blood += 0.035f * (gauss2((x - 0.28f) * aspect, y - 0.58f, 0.08f) + gauss2((x - 0.72f) * aspect, y - 0.58f, 0.08f));
            // Freckles and the mole.
            freckle_grid.visit(x, y, [&](const Spot& s) {
                const float dx = (x - s.x) * aspect, dy = y - s.y;
                if (std::fabs(dx) > 4 * s.r || std::fabs(dy) > 4 * s.r) return;
                melanin += s.amount * gauss2(dx, dy, s.r);
            });
            const float mole = gauss2((x - 0.64f) * aspect, y - 0.70f, 0.012f);
            melanin = melanin * (1 - mole) + 0.32f * mole;
            // Lips: an ellipse with a soft edge.
            const float le = std::hypot((x - 0.5f) / 0.13f, (y - 0.80f) / 0.045f);
            const float lip = 1 - smooth_step(0.85f, 1.05f, le);
            blood = blood * (1 - lip) + 0.07f * lip;
            oxygenation = oxygenation * (1 - lip) + 0.82f * lip;
            thickness = thickness * (1 - lip) + 60.0f * lip;
            melanin = melanin * (1 - 0.4f * lip);
            // Stubble: dark dots (pigmented hair shafts, partly shadowing the skin).
            stubble_grid.visit(x, y, [&](const Spot& s) {
                const float dx = (x - s.x) * aspect, dy = y - s.y;
                if (std::fabs(dx) > 3 * s.r || std::fabs(dy) > 3 * s.r) return;
                const float w = gauss2(dx, dy, s.r);
                melanin = melanin * (1 - w) + 0.2f * w;
                occlusion = std::min(occlusion, o0 * (1 - 0.2f * w));
            });
            // Creases: nasolabial folds (two arcs) and under-eye lines carry occlusion.
            for (float side : {-1.0f, 1.0f}) {
                const float cx = 0.5f + side * 0.16f, cy = 0.66f;
                const float t = (y - cy) / 0.12f;
                const float arc_x = cx + side * 0.04f * t * t;  // bows outwards
                const float d = (x - arc_x) * aspect;
                const float along = 1 - smooth_step(0.8f, 1.0f, std::fabs(t));
                occlusion = std::min(occlusion, o0 * (1 - 0.45f * along * gauss2(d, 0, 0.008f)));
                const float ex = 0.5f + side * 0.2f, ey = 0.34f;
                const float e_t = (x - ex) / 0.07f;
                const float e_d = y - (ey + 0.015f * e_t * e_t);
                const float e_along = 1 - smooth_step(0.8f, 1.0f, std::fabs(e_t));
                occlusion = std::min(occlusion, o0 * (1 - 0.3f * e_along * gauss2(0, e_d, 0.005f)));
            }
            const size_t i = size_t(py) * size_t(width) + size_t(px);
            f.params[0][i] = std::clamp(melanin, 0.01f, 0.40f);
            f.params[1][i] = std::clamp(eumelanin, skin.eumelanin_lo, skin.eumelanin_hi);
            f.params[2][i] = std::clamp(blood, 0.002f, 0.19f);
            f.params[3][i] = std::clamp(oxygenation, skin.oxygenation_lo, skin.oxygenation_hi);
            f.params[4][i] = std::clamp(thickness, skin.thickness_lo_um, skin.thickness_hi_um);
            f.occlusion[i] = std::clamp(occlusion, 0.3f, 1.0f);
        }
    }
    return f;
}

}  // namespace skinspace
