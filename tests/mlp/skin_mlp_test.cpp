// SkinMlp on the small maps table: deterministic training, save / load round trip, refusal of
// bad or foreign weights files, the inverse's outputs inside the box, and `--method mlp` /
// `train-mlp` from the CLI.
#include <gtest/gtest.h>

#include "core/csv_table.h"

#include <cmath>
#include <fstream>
#include <random>

#include "forward/maps_fixture.h"
#include "inverse/maps_csv.h"
#include "inverse/mlp_invert.h"
#include "mlp/train_mlp.h"
#include "support/cli.h"

namespace skinspace {
namespace {

using testing::maps_table;
using testing::maps_table_path;

MlpTrainOptions tiny_options(uint64_t seed = 3) {
    MlpTrainOptions o;
    o.seed = seed;
    o.encoder_hidden = {8};
    o.decoder_hidden = {8};
    o.samples = 512;
    o.batch = 64;
    o.decoder_epochs = 3;
    o.encoder_epochs = 3;
    return o;
}

const ForwardMap& forward() {
    static const ForwardMap f(maps_table());
    return f;
}

const SkinMlp& tiny_mlp() {
    static const SkinMlp m = train_skin_mlp(forward(), tiny_options());
    return m;
}

TEST(SkinMlp, SameSeedGivesIdenticalWeights) {
    const SkinMlp a = train_skin_mlp(forward(), tiny_options());
    const SkinMlp& b = tiny_mlp();
    EXPECT_EQ(a.encoder.params(), b.encoder.params());
    EXPECT_EQ(a.decoder.params(), b.decoder.params());
    const SkinMlp c = train_skin_mlp(forward(), tiny_options(4));
    EXPECT_NE(a.encoder.params(), c.encoder.params());
}

TEST(SkinMlp, TrainingLowersTheLosses) {
    MlpTrainOptions o = tiny_options();
    o.decoder_epochs = 1;
    o.encoder_epochs = 1;
    MlpTrainReport r1, r2;
    train_skin_mlp(forward(), o, &r1);
    o.decoder_epochs = 20;
    o.encoder_epochs = 20;
    train_skin_mlp(forward(), o, &r2);
    EXPECT_LT(r2.decoder_loss, r1.decoder_loss);
    EXPECT_LT(r2.encoder_loss.total(), r1.encoder_loss.total());
}

TEST(SkinMlp, SaveLoadRoundTripIsExact) {
    testing::TempDir dir;
    const std::string path = dir.file("w_mlp.bin");
    tiny_mlp().save(path);
    const SkinMlp m = SkinMlp::load(path, maps_table().get());
    EXPECT_EQ(m.encoder.params(), tiny_mlp().encoder.params());
    EXPECT_EQ(m.decoder.params(), tiny_mlp().decoder.params());
    EXPECT_EQ(m.provenance.options, tiny_mlp().provenance.options);
    const float rgb[6] = {0.4f, 0.25f, 0.2f, 0.1f, 0.05f, 0.03f};
    float f1[12], f2[12];
    m.encode(rgb, 2, f1);
    tiny_mlp().encode(rgb, 2, f2);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(f1[i], f2[i]) << i;
}

TEST(SkinMlp, BadFilesAreRefusedNamingTheFile) {
    testing::TempDir dir;
    const std::string path = dir.file("w_mlp.bin");
    auto expect_error = [&](const std::string& p, const std::string& part) {
        try {
            SkinMlp::load(p, maps_table().get());
            ADD_FAILURE() << "no error for " << part;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    expect_error(dir.file("missing.bin"), "cannot open");
    std::ofstream(dir.file("text.bin")) << "hello world, not weights";
    expect_error(dir.file("text.bin"), "magic");
    tiny_mlp().save(path);
    std::string bytes = testing::slurp(path);
    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;
    std::ofstream(dir.file("flip.bin"), std::ios::binary) << flipped;
    expect_error(dir.file("flip.bin"), "checksum");
    std::ofstream(dir.file("short.bin"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    expect_error(dir.file("short.bin"), "not a valid");
    SkinMlp other = tiny_mlp();
    other.table_id ^= 1;
    other.save(dir.file("other.bin"));
    expect_error(dir.file("other.bin"), "another table");
}

TEST(SkinMlp, InverseStaysInTheBoxAndFlagsBadInput) {
    const float nan = std::nanf("");
    const float rgb[] = {0.4f, 0.25f, 0.2f, 0.f, -1.f, 0.2f, nan, 0.2f, 0.2f, 100.f, 100.f, 100.f};
    InverseResult out[4];
    mlp_invert(tiny_mlp(), forward(), rgb, 4, out);
    for (int i = 0; i < 4; ++i) {
        const auto a = params_to_array(out[i].params);
        for (int d = 0; d < kParamCount; ++d) {
            const Axis& ax = maps_table()->grid.axes[size_t(d)];
            EXPECT_GE(a[size_t(d)], ax.min * (1 - 1e-5)) << i << " " << d;
            EXPECT_LE(a[size_t(d)], ax.max * (1 + 1e-5)) << i << " " << d;
        }
        EXPECT_GT(out[i].occlusion, 0);
        EXPECT_LE(out[i].occlusion, 1.0);
    }
    EXPECT_FALSE(out[1].in_gamut);
    EXPECT_FALSE(out[2].in_gamut);
    EXPECT_EQ(out[2].residual_de00, kInvalidResidual);
    EXPECT_EQ(out[2].occlusion, 1.0);
    EXPECT_TRUE(std::isfinite(out[0].residual_de00));
}

TEST(SkinMlp, PathForTable) {
    EXPECT_EQ(mlp_path_for("lut/default.h5"), "lut/default_mlp.bin");
    EXPECT_EQ(mlp_path_for("/a.b/t"), "/a.b/t_mlp.bin");
}

TEST(SkinMlpCli, TrainAndInvertCsvWithMethodMlp) {
    testing::TempDir dir;
    const std::string w = dir.file("t_mlp.bin"), csv = dir.file("in.csv"), out = dir.file("out.csv");
    auto r = testing::run_cli("train-mlp --table '" + maps_table_path() + "' -o '" + w +
                                  "' --samples 512 --batch 64 --encoder-hidden 8 --decoder-hidden 8 "
                                  "--decoder-epochs 2 --encoder-epochs 2 --seed 9 -q",
                              dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ofstream(csv) << "r,g,b\n0.4,0.25,0.2\n0.2,0.1,0.08\n";
    r = testing::run_cli("invert --table '" + maps_table_path() + "' --rgb-csv '" + csv + "' -o '" + out +
                             "' --method mlp --mlp '" + w + "'",
                         dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string text = testing::slurp(out);
    EXPECT_NE(text.find("melanin"), std::string::npos) << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;
    // A missing weights file: a clear error naming it.
    r = testing::run_cli("invert --table '" + maps_table_path() + "' --rgb-csv '" + csv + "' -o '" + out +
                             "' --method mlp --mlp '" + dir.file("none.bin") + "'",
                         dir.path().string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("none.bin"), std::string::npos) << r.err;
    // The decoder as the forward map: the table path's columns, a spectrum per wavelength, and
    // the same value the library's decoder gives.
    const std::string params = dir.file("p.csv"), fwd = dir.file("f.csv");
    std::ofstream(params) << "melanin,eumelanin_ratio,blood,oxygenation,thickness_um\n0.05,0.74,0.02,0.75,100\n";
    r = testing::run_cli("forward --table '" + maps_table_path() + "' --params-csv '" + params + "' -o '" + fwd +
                             "' --method mlp --spectrum --mlp '" + w + "'",
                         dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CsvTable t = read_csv_table(fwd, CsvReadOptions{false, false});
    const SkinMlp net = SkinMlp::load(w);
    const SkinParams p{0.05, 0.74, 0.02, 0.75, 100};
    float ln_rgb[3];
    net.decode_params(&p, 1, ln_rgb);
    auto column = [&](const std::string& name) {
        for (size_t j = 0; j < t.names.size(); ++j)
            if (t.names[j] == name) return j == 0 ? t.x[0] : t.columns[j - 1][0];
        ADD_FAILURE() << "no column " << name;
        return 0.0;
    };
    EXPECT_NEAR(column("r_lin"), std::exp(ln_rgb[0]), 1e-6 * std::exp(ln_rgb[0]));
    EXPECT_NEAR(column("b_lin"), std::exp(ln_rgb[2]), 1e-6 * std::exp(ln_rgb[2]));
    EXPECT_EQ(t.names.size(), 5u + 10u + net.wavelengths_nm.size());
}

}  // namespace
}  // namespace skinspace
