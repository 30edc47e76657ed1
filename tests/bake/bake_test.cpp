#include "bake/bake.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <omp.h>

#include "mc/analog.h"
#include "physics/skin_optics.h"
#include "table/table_io.h"
#include "table_fixtures.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

void expect_same_datasets(const SkinTable& a, const SkinTable& b) {
    EXPECT_EQ(a.coefficients, b.coefficients);
    EXPECT_EQ(a.basis, b.basis);
    EXPECT_EQ(a.mean_ln_r, b.mean_ln_r);
    EXPECT_EQ(a.full_spectra, b.full_spectra);
    EXPECT_EQ(a.spectra_stderr, b.spectra_stderr);
    EXPECT_EQ(a.xyz, b.xyz);
    EXPECT_EQ(a.rgb_linear, b.rgb_linear);
    EXPECT_EQ(a.lab, b.lab);
    EXPECT_EQ(a.provenance.model_toml, b.provenance.model_toml);
    EXPECT_EQ(a.provenance.seed, b.provenance.seed);
}

SkinTable bake_to(const BakeConfig& c, const std::string& path, int threads) {
    int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    BakeOptions o;
    o.output = path;
    o.progress = false;
    run_bake(c, o);
    omp_set_num_threads(before);
    return read_table(path);
}

TEST(Bake, TableDependsOnlyOnConfigNotThreads) {
    testing::TempDir dir;
    BakeConfig c = testing::tiny_bake();
    SkinTable one = bake_to(c, dir.file("t1.h5"), 1);
    SkinTable two = bake_to(c, dir.file("t2.h5"), 2);
    expect_same_datasets(one, two);
    EXPECT_FALSE(fs::exists(dir.file("t1.h5.ckpt")));  // checkpoints removed after success
}

TEST(Bake, ShardedAndMergedEqualsSingleProcess) {
    testing::TempDir dir;
    BakeConfig c = testing::tiny_bake();
    SkinTable single = bake_to(c, dir.file("single.h5"), 2);
    std::vector<std::string> parts;
    for (int i : {2, 0, 1}) {  // any order
        BakeOptions o;
        o.output = dir.file("part" + std::to_string(i) + ".shard");
        o.shard_index = i;
        o.shard_count = 3;
        o.progress = false;
        run_bake(c, o);
        parts.push_back(o.output);
    }
    merge_shards(parts, dir.file("merged.h5"), false);
    expect_same_datasets(single, read_table(dir.file("merged.h5")));
    // A missing shard is named.
    try {
        merge_shards({parts[0], parts[1]}, dir.file("bad.h5"), false);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("is missing"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir.file("bad.h5")));
}

TEST(Bake, ResumesFromCheckpointsToIdenticalTable) {
    testing::TempDir dir;
    BakeConfig c = testing::tiny_bake();
    SkinTable fresh = bake_to(c, dir.file("fresh.h5"), 2);
    // Simulate an interrupted bake: wavelength 0 finished, wavelength 1's checkpoint torn.
    std::string out = dir.file("resumed.h5");
    fs::create_directories(out + ".ckpt");
    write_checkpoint(out + ".ckpt/w0.bin", bake_wavelength(c, 0));
    std::string rec = serialize_record(bake_wavelength(c, 1));
    std::ofstream(out + ".ckpt/w1.bin", std::ios::binary) << rec.substr(0, rec.size() / 2);
    BakeOptions o;
    o.output = out;
    o.progress = false;
    BakeSummary s = run_bake(c, o);
    EXPECT_EQ(s.wavelengths_resumed, 1u);
    EXPECT_EQ(s.wavelengths_computed, c.wavelengths_nm.size() - 1);
    expect_same_datasets(fresh, read_table(out));
}

TEST(Bake, CheckpointOfAnotherConfigIsNotReused) {
    BakeConfig a = testing::tiny_bake(3000), b = testing::tiny_bake(3001);
    testing::TempDir dir;
    write_checkpoint(dir.file("w0.bin"), bake_wavelength(a, 0));
    WavelengthRecord r;
    std::string why;
    EXPECT_FALSE(read_checkpoint(dir.file("w0.bin"), b.identity_hash(), b.grid.node_count(), r, &why));
    EXPECT_NE(why.find("another config"), std::string::npos) << why;
    EXPECT_TRUE(read_checkpoint(dir.file("w0.bin"), a.identity_hash(), a.grid.node_count(), r));
}

TEST(Bake, NodesAgreeWithAnalogMonteCarlo) {
    // Independent path: each table node is a white estimate; the analog estimator traces the
    // same tone with absorption along the walk (other seed). Their difference is within
    // kSigma combined standard errors (4 sigma: 12 comparisons, P(any > 4 sigma) < 1e-3).
    constexpr double kSigma = 4.0;
    BakeConfig c = testing::tiny_bake(20000, "460,600,800", 3);
    SkinOptics optics(c.model);
    const Grid& g = c.grid;
    auto vm = g.axes[0].values(), phi = g.axes[1].values(), vb = g.axes[2].values(), s = g.axes[3].values(),
         t = g.axes[4].values();
    for (size_t w = 0; w < c.wavelengths_nm.size(); ++w) {
        WavelengthRecord rec = bake_wavelength(c, w);
        double l = c.wavelengths_nm[w];
        mc::Medium m;
        m.mu_s_per_cm = optics.mu_s_per_cm(l);
        m.g = optics.g(l);
        for (auto [i, j, k] : {std::array<size_t, 3>{0, 0, 0}, {3, 2, 1}, {5, 5, 2}, {2, 4, 2}}) {
            size_t im = i / 2, ip = i % 2, ib = j / 2, is = j % 2;
            double ae = optics.mu_a_epidermis_per_cm(vm[im], phi[ip], l);
            double ad = optics.mu_a_dermis_per_cm(vb[ib], s[is], l);
            mc::Estimate e = mc::simulate_analog(m, t[k] * 1e-4, ae, ad, 20000, 99, 1000 + w);
            size_t n = g.node(i, j, k);
            double sigma = std::hypot(e.R_stderr, rec.stderr_[n]);
            EXPECT_NEAR(rec.reflectance[n], e.R, kSigma * sigma)
                << l << " nm, node " << n << " (mu_a_epi " << ae << ", mu_a_derm " << ad << ", t " << t[k] << " um)";
        }
    }
}

TEST(BakeConfig, ErrorsNameKeyValueAndRange) {
    auto expect = [](const std::string& text, const std::string& part) {
        try {
            parse_bake_config(text, "bad.toml", testing::root() + "/config");
            FAIL() << part;
        } catch (const std::exception& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    std::string ok = testing::tiny_bake_text();
    auto sub = [&](const std::string& a, const std::string& b) {
        std::string s = ok;
        s.replace(s.find(a), a.size(), b);
        return s;
    };
    expect(sub("seed = 11", "seed = 11\nsed = 3"), "unknown key 'bake.sed'");
    expect(sub("walks = 3000", "walks = 10"), "bake.walks");
    expect(sub("walks = 3000", "walks = 10"), "[1000, 1000000000]");
    expect(sub("nodes = 3\nwarp = \"cbrt\"", "nodes = 1\nwarp = \"cbrt\""), "grid.melanin.nodes");
    expect(sub("warp = \"cbrt\"", "warp = \"log\""), "valid: linear, sqrt, cbrt, quartic_root");
    expect(sub("model = \"model.toml\"", "model = \"nope.toml\""), "does not exist");
    expect(sub("pca_components = 3", "pca_components = 30"), "exceeds the number of wavelengths");
    // A wavelength outside the model's data parses, and is refused by the bake before any work.
    BakeConfig far = parse_bake_config(sub("420,560,700,940", "420,560,700,1200"), "far.toml", testing::root() + "/config");
    testing::TempDir dir;
    BakeOptions o;
    o.output = dir.file("x.h5");
    o.progress = false;
    try {
        run_bake(far, o);
        FAIL();
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("1200 nm is outside the model's data"), std::string::npos) << e.what();
    }
}

TEST(Bake, UnwritableOutputFailsBeforeAnyWork) {
    BakeConfig c = testing::tiny_bake();
    BakeOptions o;
    o.output = "/nonexistent_dir_q/t.h5";
    o.progress = false;
    try {
        run_bake(c, o);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace skinspace
