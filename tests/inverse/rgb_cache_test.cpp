// RgbCache on the small test table: closure with and without refinement, file round trip and
// refusals (other table, corruption, truncation), bad inputs, batch = single.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <omp.h>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "core/checksum.h"
#include "inverse/cache_fixture.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

constexpr int kTestResolution = testing::kTestCacheResolution;

const InverseMap& inverse() { return testing::test_inverse(); }
const RgbCache& cache() { return testing::test_cache(); }

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[size_t(q * double(v.size() - 1))];
}

// dE00(forward(inverse(rgb)), rgb) of the cache path on held-out tones, occlusion 1.
std::vector<double> closure(CacheRefine refine, int tones, uint64_t seed, bool fallback = false) {
    const ForwardMap& f = inverse().forward();
    std::mt19937_64 rng(seed);
    std::vector<double> de;
    for (int i = 0; i < tones; ++i) {
        ForwardColor c = f.color(testing::random_typical(rng));
        InverseResult r = cache().invert(inverse(), c.rgb_linear, refine, fallback);
        ForwardColor back = f.color(r.params);
        EXPECT_FALSE(back.clamped) << "tone " << i;
        EXPECT_GT(r.occlusion, 0);
        EXPECT_LE(r.occlusion, 1 + 1e-6);
        double d = ciede2000(xyz_to_lab(r.occlusion * back.xyz, f.white_xyz()), c.lab);
        EXPECT_NEAR(d, r.residual_de00, 1e-6) << "the reported residual is the true one, tone " << i;
        de.push_back(d);
    }
    return de;
}

// family_start: the refit's start is the blend of the heaviest corner's family only.
TEST(RgbCache, RefitStartsFromTheHeaviestCornersFamily) {
    FitVector span;
    span << 1, 1, 1, 1, 10, 1;
    FitVector a, b;
    a << 0.3, 0.1, 0.3, 0.15, 3.0, -2.6;  // o ~ 0.07, little melanin
    b = a;
    b[0] = 0.7;                             // more melanin,
    b[kParamCount] = -0.5;                  // o ~ 0.6: another member, > kFamilySpan away
    FitVector corners[8];
    bool valid[8];
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> jitter(-0.05, 0.05);
    for (int c = 0; c < 8; ++c) {
        corners[c] = c < 5 ? a : b;
        for (int k = 0; k < kFitDims; ++k) corners[c][k] += jitter(rng) * span[k];
        valid[c] = true;
    }
    auto blend = [&](const float w[8], int lo, int hi) {
        FitVector s = FitVector::Zero();
        double t = 0;
        for (int c = lo; c < hi; ++c)
            if (valid[c]) {
                s += double(w[c]) * corners[c];
                t += double(w[c]);
            }
        return FitVector(s / t);
    };
    constexpr double kTol = 1e-12;
    FitVector start;
    // The heaviest corner (7) in family b: a's corners are left out, whatever their weights.
    const float wb[8] = {0.1f, 0.1f, 0.1f, 0.05f, 0.05f, 0.15f, 0.15f, 0.3f};
    ASSERT_TRUE(family_start(corners, valid, wb, span, start));
    EXPECT_LT((start - blend(wb, 5, 8)).cwiseAbs().maxCoeff(), kTol);
    // The heaviest (0) in a: b's are left out.
    const float wa[8] = {0.3f, 0.1f, 0.1f, 0.05f, 0.05f, 0.15f, 0.15f, 0.1f};
    ASSERT_TRUE(family_start(corners, valid, wa, span, start));
    EXPECT_LT((start - blend(wa, 0, 5)).cwiseAbs().maxCoeff(), kTol);
    // An unsolved corner is neither the heaviest nor in the blend.
    valid[0] = false;
    ASSERT_TRUE(family_start(corners, valid, wa, span, start));
    EXPECT_LT((start - blend(wa, 5, 8)).cwiseAbs().maxCoeff(), kTol) << "the heaviest solved corner is 5 (family b)";
    // One family: the start is the trilinear lookup itself.
    valid[0] = true;
    for (int c = 5; c < 8; ++c) corners[c] += a - b;
    ASSERT_TRUE(family_start(corners, valid, wb, span, start));
    EXPECT_LT((start - blend(wb, 0, 8)).cwiseAbs().maxCoeff(), kTol);
    // No solved corner: no start.
    std::fill(valid, valid + 8, false);
    EXPECT_FALSE(family_start(corners, valid, wb, span, start));
}

// The lattice points of a cache as linear sRGB, but its outer faces (there a float lookup can
// round outside the lattice).
std::vector<Eigen::Vector3d> inner_lattice_points(const RgbCache& c) {
    std::vector<Eigen::Vector3d> out;
    const int n = c.resolution();
    for (int iw = 1; iw + 1 < n; ++iw)
        for (int i1 = 1; i1 + 1 < n; ++i1)
            for (int i2 = 1; i2 + 1 < n; ++i2) {
                const double w = c.lattice_min(0) + iw * c.lattice_step(0), c1 = c.lattice_min(1) + i1 * c.lattice_step(1),
                             c2 = c.lattice_min(2) + i2 * c.lattice_step(2), lg = w - (c1 - c2) / 3.0;
                out.push_back({std::exp(lg + c1), std::exp(lg), std::exp(lg - c2)});
            }
    return out;
}

// Issue 13: the consistency passes move the corners of untrusted cells towards their
// neighbours on the family of exact solutions. Each lattice point's stored solution, read back by
// a lookup at the point and coloured by the forward map here (not the build's stored residual),
// matches the point's colour within kConsistencySlackDe00 of the same point without the passes,
// plus the float storage of both lattices; the cells the build trusts (its own check, read at
// the cells' centres) do not become fewer; and the build is the same on 1 and 2 threads (bytes
// of the saved file).
TEST(RgbCache, ConsistencyPassesKeepClosureAndDoNotLoseTrustedCells) {
    // u and ln o stored as float: ~6e-8 relative on values up to ~20 (thickness in warped
    // units), through colour slopes of up to ~1e3 dE per unit near black: ~1e-3 dE00 for each
    // of the two lattices read; 2e-3 bounds both.
    constexpr double kFloatDe00 = 2e-3;
    RgbCacheOptions o;
    o.resolution = 16;
    o.continuation_passes = 1;
    o.consistency_passes = 0;
    const RgbCache plain = RgbCache::build(inverse(), o);
    o.consistency_passes = 4;
    const int threads = omp_get_max_threads();
    omp_set_num_threads(2);
    const RgbCache consistent = RgbCache::build(inverse(), o);
    omp_set_num_threads(1);
    const RgbCache consistent_1 = RgbCache::build(inverse(), o);
    omp_set_num_threads(threads);
    const ForwardMap& f = inverse().forward();
    auto residual = [&](const RgbCache& c, const Eigen::Vector3d& rgb) {
        const float q[3] = {float(rgb[0]), float(rgb[1]), float(rgb[2])};
        FitVector x;
        if (!c.lookup(q, x)) {
            ADD_FAILURE() << "an inner lattice point missed: rgb " << rgb.transpose();
            return double(INFINITY);
        }
        WarpedParams u;
        for (int d = 0; d < kParamCount; ++d) u[d] = x[d];
        const Eigen::Vector3d target = xyz_to_lab(linear_srgb_to_xyz(rgb), f.white_xyz());
        return ciede2000(xyz_to_lab(std::exp(x[kParamCount]) * f.xyz_warped(u), f.white_xyz()), target);
    };
    size_t moved = 0, points = 0;
    for (const Eigen::Vector3d& rgb : inner_lattice_points(plain)) {
        const double a = residual(plain, rgb), b = residual(consistent, rgb);
        EXPECT_LE(b, a + kConsistencySlackDe00 + kFloatDe00) << "rgb " << rgb.transpose();
        moved += std::fabs(a - b) > 1e-6;
        ++points;
    }
    EXPECT_GT(moved, points / 100) << "the passes moved almost nothing: the check above is vacuous";
    auto trusted_cells = [](const RgbCache& c) {
        std::vector<float> centres;
        const int n = c.resolution();
        for (int iw = 0; iw + 1 < n; ++iw)
            for (int i1 = 0; i1 + 1 < n; ++i1)
                for (int i2 = 0; i2 + 1 < n; ++i2) {
                    const double w = c.lattice_min(0) + (iw + 0.5) * c.lattice_step(0),
                                 c1 = c.lattice_min(1) + (i1 + 0.5) * c.lattice_step(1),
                                 c2 = c.lattice_min(2) + (i2 + 0.5) * c.lattice_step(2), lg = w - (c1 - c2) / 3.0;
                    centres.insert(centres.end(), {float(std::exp(lg + c1)), float(std::exp(lg)), float(std::exp(lg - c2))});
                }
        std::vector<CacheSample> s(centres.size() / 3);
        c.lookup_batch(centres.data(), s.size(), s.data());
        return std::count_if(s.begin(), s.end(), [](const CacheSample& x) { return (x.flags & kCacheTrusted) != 0; });
    };
    EXPECT_GE(trusted_cells(consistent), trusted_cells(plain));

    testing::TempDir dir;
    consistent.save(dir.file("2.cache"));
    consistent_1.save(dir.file("1.cache"));
    std::ifstream a(dir.file("1.cache"), std::ios::binary), b(dir.file("2.cache"), std::ios::binary);
    const std::string ba((std::istreambuf_iterator<char>(a)), {}), bb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(ba.empty());
    EXPECT_TRUE(ba == bb) << "the build depends on the thread count";
}

// Issue 13: every lattice point is solved (off the gamut with its projection), so no colour
// inside the lattice needs a fit from scratch.
TEST(RgbCache, SolvesEveryPoint) {
    const RgbCache& c = cache();
    EXPECT_EQ(c.points(), size_t(kTestResolution) * kTestResolution * kTestResolution);
    EXPECT_EQ(c.solved_points(), c.points());
}

TEST(RgbCache, ClosureWithRefinementMeetsIssueTargets) {
    std::vector<double> nf = closure(CacheRefine::always, 400, 31, false);
    std::printf("cache + refine closure (tiny table, %d^3, no FLANN retry): median %.4f  p99 %.4f  max %.4f\n",
                kTestResolution, quantile(nf, 0.5), quantile(nf, 0.99), quantile(nf, 1.0));
    std::vector<double> de = closure(CacheRefine::always, 400, 31, true);
    double med = quantile(de, 0.5), p99 = quantile(de, 0.99);
    std::printf("cache + refine closure (tiny table, %d^3): median %.4f  p99 %.4f  max %.4f\n",
                kTestResolution, med, p99, quantile(de, 1.0));
    EXPECT_LE(med, 0.05);
    EXPECT_LE(p99, 0.3);
}

TEST(RgbCache, ClosureRefiningUntrustedCellsMeetsIssueTargets) {
    std::vector<double> de = closure(CacheRefine::untrusted, 400, 31, true);
    double med = quantile(de, 0.5), p99 = quantile(de, 0.99);
    std::printf("cache, refine untrusted cells (tiny table, %d^3): median %.4f  p99 %.4f  max %.4f\n",
                kTestResolution, med, p99, quantile(de, 1.0));
    EXPECT_LE(med, 0.05);
    EXPECT_LE(p99, 0.3);
}

TEST(RgbCache, ClosureWithoutRefinementIsReported) {
    std::vector<double> de = closure(CacheRefine::never, 400, 31);
    double med = quantile(de, 0.5), p99 = quantile(de, 0.99);
    std::printf("cache lookup closure (tiny table, %d^3, no refinement): median %.4f  p99 %.4f  max %.4f\n",
                kTestResolution, med, p99, quantile(de, 1.0));
    // A loose regression bound at this low test resolution (the issue figures are measured on
    // the default table at the default resolution).
    constexpr double kMedianBound = 1.0;
    EXPECT_LE(med, kMedianBound);
}

TEST(RgbCache, SaveLoadRoundTrip) {
    testing::TempDir dir;
    const std::string p = dir.file("t.cache");
    cache().save(p);
    RgbCache c = RgbCache::load(p, inverse().forward().table());
    EXPECT_EQ(c.resolution(), cache().resolution());
    EXPECT_EQ(c.solved_points(), cache().solved_points());
    std::mt19937_64 rng(2);
    for (int i = 0; i < 50; ++i) {
        Eigen::Vector3d rgb = inverse().forward().color(testing::random_typical(rng)).rgb_linear;
        float q[3] = {float(rgb[0]), float(rgb[1]), float(rgb[2])};
        FitVector a, b;
        ASSERT_TRUE(cache().lookup(q, a)) << rgb.transpose();
        ASSERT_TRUE(c.lookup(q, b));
        EXPECT_EQ(a, b) << i;
    }
}

TEST(RgbCache, RefusesACacheSolvedByAnotherInverse) {
    testing::TempDir dir;
    const std::string p = dir.file("t.cache");
    cache().save(p);
    EXPECT_EQ(RgbCache::load(p, inverse().forward().table(), &inverse()).inverse_id(), inverse().identity());
    InverseOptions o;
    o.posterior.unoccluded_fraction = 0.25;  // another prior: other solutions
    InverseMap other(inverse().forward_ptr(), o);
    EXPECT_NE(other.identity(), inverse().identity());
    try {
        RgbCache::load(p, other.forward().table(), &other);
        FAIL() << "loaded a cache solved by another inverse";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("solved by another inverse"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("skinspace build-cache"), std::string::npos) << e.what();
    }
}

TEST(RgbCache, RefusesAnotherTable) {
    testing::TempDir dir;
    const std::string p = dir.file("t.cache");
    cache().save(p);
    SkinTable other = inverse().forward().table();
    other.xyz[0] *= 1.001f;
    EXPECT_NE(table_identity(other), table_identity(inverse().forward().table()));
    try {
        RgbCache::load(p, other);
        FAIL() << "loaded a cache of another table";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("built from another table"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("skinspace build-cache"), std::string::npos) << e.what();
    }
}

// Saves the shared cache to `path` and returns the file's bytes.
std::string save_and_read(const std::string& path) {
    cache().save(path);
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(RgbCache, RefusesCorruptTruncatedAndForeignFiles) {
    testing::TempDir dir;
    const std::string p = dir.file("t.cache");
    const std::string bytes = save_and_read(p);
    const SkinTable& t = inverse().forward().table();
    auto expect_refused = [&](const std::string& content, const std::string& what) {
        std::ofstream(p, std::ios::binary | std::ios::trunc) << content;
        try {
            RgbCache::load(p, t);
            ADD_FAILURE() << "accepted: " << what;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "names the file: " << e.what();
        }
    };
    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;
    expect_refused(flipped, "checksum mismatch");
    expect_refused(bytes.substr(0, bytes.size() - 100), "checksum mismatch");
    expect_refused(bytes.substr(0, 10), "truncated");
    expect_refused("r,g,b\n0.1,0.2,0.3\n", "not a skinspace RGB cache");
    std::string version = bytes;
    version[8] = 99;
    expect_refused(version, "format version 99");
    EXPECT_THROW(RgbCache::load(dir.file("missing.cache"), t), std::runtime_error);
}

// load() reads a well-formed file straight into the lattice and any other through one buffer
// (rgb_cache_file.cpp); either way a damaged file gets the message of the format's order
// (the checksum before the header's fields), and bytes between the data and the checksum
// count in it.
TEST(RgbCache, BothReadersReportTheChecksumFirst) {
    testing::TempDir dir;
    const std::string p = dir.file("t.cache");
    const std::string bytes = save_and_read(p);
    const SkinTable& t = inverse().forward().table();
    auto message = [&](const std::string& content) -> std::string {
        std::ofstream(p, std::ios::binary | std::ios::trunc) << content;
        try {
            RgbCache::load(p, t);
        } catch (const std::runtime_error& e) {
            return e.what();
        }
        return "";
    };
    // Every byte of the header after the version (type sizes, lattice, identities, sizes), and
    // the stored checksum itself: the direct reader declines or finds the mismatch, and the
    // message is the checksum's.
    for (size_t off = 12; off < 200; ++off) {
        std::string flipped = bytes;
        flipped[off] ^= 0x04;
        EXPECT_NE(message(flipped).find("checksum mismatch"), std::string::npos) << "offset " << off;
    }
    std::string last = bytes;
    last.back() ^= 0x01;
    EXPECT_NE(message(last).find("checksum mismatch"), std::string::npos);
    // Bytes after the data: checksummed (a valid checksum over them loads the same lattice).
    std::string extra = bytes.substr(0, bytes.size() - 8) + "12345678";
    EXPECT_NE(message(extra + bytes.substr(bytes.size() - 8)).find("checksum mismatch"), std::string::npos);
    const uint64_t sum = fnv1a64(extra.data(), extra.size());
    extra.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    EXPECT_EQ(message(extra), "");
    const RgbCache c = RgbCache::load(p, t);
    EXPECT_EQ(c.solved_points(), cache().solved_points());
    std::mt19937_64 rng(4);
    for (int i = 0; i < 20; ++i) {
        const Eigen::Vector3d rgb = inverse().forward().color(testing::random_typical(rng)).rgb_linear;
        const float q[3] = {float(rgb[0]), float(rgb[1]), float(rgb[2])};
        FitVector a, b;
        ASSERT_TRUE(cache().lookup(q, a));
        ASSERT_TRUE(c.lookup(q, b));
        EXPECT_EQ(a, b) << i;
    }
}

TEST(RgbCache, AnyInputIsSafe) {
    double inf = INFINITY, nan = NAN;
    std::vector<Eigen::Vector3d> bad = {{0, 0, 1},       {0, 0, 0},       {1, 1, 1},     {-0.1, 0.2, 0.3},
                                        {nan, 0.2, 0.2}, {inf, 0.2, 0.2}, {-inf, nan, 1}, {1e6, 1e6, 1e6}};
    for (const auto& c : bad)
        for (CacheRefine refine : {CacheRefine::never, CacheRefine::untrusted, CacheRefine::always})
            for (bool fallback : {false, true}) {
                InverseResult r = cache().invert(inverse(), c, refine, fallback);
                for (double v : params_to_array(r.params)) EXPECT_TRUE(std::isfinite(v)) << c.transpose();
                EXPECT_TRUE(std::isfinite(r.occlusion) && std::isfinite(r.residual_de00)) << c.transpose();
                for (double v : r.uncertainty) EXPECT_TRUE(std::isfinite(v)) << c.transpose();
                EXPECT_FALSE(r.in_gamut) << c.transpose() << " refine " << int(refine) << " fallback " << fallback;
            }
    std::vector<float> rgb;
    for (const auto& c : bad)
        for (int k = 0; k < 3; ++k) rgb.push_back(float(c[k]));
    std::vector<CacheSample> out(bad.size());
    cache().lookup_batch(rgb.data(), bad.size(), out.data());
    // Invalid colours miss. A valid colour off the gamut inside the lattice ((1, 1, 1)) may sit
    // in a trusted cell (its lookup is its projection, issue 13); in_gamut is 0 above.
    for (size_t i = 0; i < bad.size(); ++i)
        if (!(bad[i].allFinite() && bad[i].minCoeff() > 0)) {
            EXPECT_FALSE(out[i].flags & kCacheTrusted) << bad[i].transpose();
            EXPECT_FALSE(out[i].flags & kCacheHit) << bad[i].transpose();
        }
}

// A valid colour outside the lattice (here a model colour 20x too bright, or 100x too dark, or
// pushed off the chromaticity box) is read at the lattice box and fitted
// once from there (its projection), not by the FLANN path. Checked against that path, the
// independent projection: the two residuals agree within kProjectionAgreeDe00 for most colours
// (both are local fits of the same CIEDE2000 cost; neither is a global minimum), and never is
// the cache's worse by more than kProjectionWorstDe00 on these near-gamut colours.
TEST(RgbCache, OutsideTheLatticeIsProjectedFromTheBox) {
    constexpr double kProjectionAgreeDe00 = 0.1, kProjectionWorstDe00 = 2.0;
    const ForwardMap& f = inverse().forward();
    std::mt19937_64 rng(77);
    int outside = 0, agree = 0;
    for (int i = 0; i < 90; ++i) {
        Eigen::Vector3d rgb = f.color(testing::random_typical(rng)).rgb_linear;
        if (i % 3 == 0) rgb *= 20.0;
        else if (i % 3 == 1) rgb *= 0.01;
        else rgb = Eigen::Vector3d(rgb[0] * 6.0, rgb[1], rgb[2] * 0.15);
        const float q[3] = {float(rgb[0]), float(rgb[1]), float(rgb[2])};
        FitVector x;
        if (cache().lookup(q, x)) continue;  // still inside the (padded) lattice
        ++outside;
        const InverseResult never = cache().invert(inverse(), rgb, CacheRefine::never, false);
        const InverseResult fit = cache().invert(inverse(), rgb, CacheRefine::untrusted, false);
        const InverseResult flann = inverse().invert(rgb);
        for (const InverseResult* r : {&never, &fit}) {
            EXPECT_LT(r->residual_de00, kInvalidResidual) << "a projection, not the miss result: " << rgb.transpose();
            for (double v : params_to_array(r->params)) EXPECT_TRUE(std::isfinite(v));
        }
        EXPECT_LE(fit.residual_de00, never.residual_de00 + 1e-9) << "the fit starts from the box's solution";
        EXPECT_LE(fit.residual_de00, flann.residual_de00 + kProjectionWorstDe00) << rgb.transpose();
        agree += fit.residual_de00 <= flann.residual_de00 + kProjectionAgreeDe00;
    }
    ASSERT_GE(outside, 30) << "the colours must leave the lattice to test this";
    EXPECT_GE(agree, outside * 9 / 10) << agree << " of " << outside;
}

TEST(RgbCache, BatchEqualsSingle) {
    std::mt19937_64 rng(5);
    std::vector<float> rgb;
    for (int i = 0; i < 256; ++i) {
        Eigen::Vector3d c = inverse().forward().color(testing::random_typical(rng)).rgb_linear;
        for (int k = 0; k < 3; ++k) rgb.push_back(float(c[k]));
    }
    std::vector<CacheSample> out(256);
    cache().lookup_batch(rgb.data(), 256, out.data());
    std::vector<InverseResult> res(256);
    cache().invert_batch(inverse(), rgb.data(), 256, res.data(), CacheRefine::never);
    int hits = 0;
    for (int i = 0; i < 256; ++i) {
        FitVector x;
        bool hit = cache().lookup(&rgb[3 * i], x);
        ASSERT_EQ(hit, bool(out[i].flags & kCacheHit)) << i;
        if (!hit) continue;
        ++hits;
        WarpedParams u;
        for (int d = 0; d < kParamCount; ++d) u[d] = x[d];
        auto a = params_to_array(inverse().forward().from_warped(u));
        for (int d = 0; d < kParamCount; ++d) {
            EXPECT_NEAR(out[i].params[d], a[d], 1e-5 * std::max(1.0, std::abs(a[d]))) << i << " axis " << d;
            EXPECT_NEAR(params_to_array(res[i].params)[d], a[d], 1e-9 * std::max(1.0, std::abs(a[d]))) << i;
        }
        EXPECT_NEAR(out[i].occlusion, std::exp(x[kParamCount]), 1e-5) << i;
    }
    EXPECT_EQ(hits, 256) << "typical tones are inside the lattice";
}

TEST(RgbCache, RejectsBadOptions) {
    RgbCacheOptions o;
    o.resolution = 3;
    EXPECT_THROW(RgbCache::build(inverse(), o), std::invalid_argument);
    o = RgbCacheOptions{};
    o.min_occlusion = 0;
    EXPECT_THROW(RgbCache::build(inverse(), o), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
