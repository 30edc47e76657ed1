// A table read without its spectra (TableReadOptions::load_spectra = false, load_colour_table,
// read_table_identity): the same identity, colours, forward colours and inverse as a full
// read, and every spectrum path refuses with std::logic_error instead of reading empty arrays.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>

#include "bake/table_fixtures.h"
#include "color/color_matcher.h"
#include "forward/maps_fixture.h"
#include "inverse/inverse_map.h"
#include "inverse/maps_csv.h"
#include "table/table_identity.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

TableReadOptions colours_only() {
    TableReadOptions o;
    o.load_stderr = false;
    o.load_spectra = false;
    return o;
}

// The table baked with its spectra in full (pca_components = 0), once per process.
const std::string& full_spectra_table_path() {
    static testing::TempDir dir;
    static const std::string path = [] {
        BakeOptions o;
        o.output = dir.file("full.h5");
        o.progress = false;
        run_bake(testing::tiny_bake(1500, "420,560,700,940", 0), o);
        return o.output;
    }();
    return path;
}

void expect_same_colours(const SkinTable& full, const SkinTable& colours) {
    EXPECT_EQ(table_identity(colours), table_identity(full));
    EXPECT_EQ(colours.nodes(), full.nodes());
    for (int d = 0; d < kParamCount; ++d) {
        EXPECT_EQ(colours.grid.axes[size_t(d)].nodes, full.grid.axes[size_t(d)].nodes);
        EXPECT_EQ(colours.grid.axes[size_t(d)].min, full.grid.axes[size_t(d)].min);
        EXPECT_EQ(colours.grid.axes[size_t(d)].max, full.grid.axes[size_t(d)].max);
        EXPECT_EQ(colours.grid.axes[size_t(d)].warp, full.grid.axes[size_t(d)].warp);
    }
    EXPECT_EQ(colours.wavelengths_nm, full.wavelengths_nm);
    EXPECT_EQ(colours.xyz, full.xyz);
    EXPECT_EQ(colours.rgb_linear, full.rgb_linear);
    EXPECT_EQ(colours.lab, full.lab);
    EXPECT_EQ(colours.pca_components, full.pca_components) << "how the file stores them, still known";
    EXPECT_EQ(colours.provenance.created_utc, full.provenance.created_utc);
    EXPECT_EQ(colours.provenance.model_toml, full.provenance.model_toml);
    EXPECT_TRUE(full.spectra_loaded);
    EXPECT_FALSE(colours.spectra_loaded);
    EXPECT_TRUE(colours.coefficients.empty());
    EXPECT_TRUE(colours.basis.empty());
    EXPECT_TRUE(colours.mean_ln_r.empty());
    EXPECT_TRUE(colours.full_spectra.empty());
    EXPECT_TRUE(colours.spectra_stderr.empty());
}

// Runs f, which must throw std::logic_error saying the spectra were not read.
template <class F>
void expect_refused(F f, const std::string& who) {
    try {
        f();
        ADD_FAILURE() << who << " did not throw on a table without spectra";
    } catch (const std::logic_error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(who), std::string::npos) << m;
        EXPECT_NE(m.find("without its spectra"), std::string::npos) << m;
        EXPECT_NE(m.find("load_spectra"), std::string::npos) << "says what to do: " << m;
    }
}

TEST(ColourTable, HasTheSameIdentityAndColoursAsAFullRead) {
    const std::string& path = testing::maps_fixture().path;
    const SkinTable full = read_table(path);
    expect_same_colours(full, read_table(path, colours_only()));
    expect_same_colours(full, *load_colour_table(path));
    EXPECT_EQ(read_table_identity(path), table_identity(full));
    // Stored in full rather than as a PCA.
    const SkinTable full0 = read_table(full_spectra_table_path());
    ASSERT_EQ(full0.pca_components, 0);
    ASSERT_FALSE(full0.full_spectra.empty());
    expect_same_colours(full0, read_table(full_spectra_table_path(), colours_only()));
    EXPECT_EQ(read_table_identity(full_spectra_table_path()), table_identity(full0));
}

TEST(ColourTable, ForwardColoursAndTheInverseAreUnchanged) {
    const std::string& path = testing::maps_fixture().path;
    const auto full = std::make_shared<const ForwardMap>(load_map_table(path));
    const auto colours = std::make_shared<const ForwardMap>(load_colour_table(path));
    EXPECT_TRUE(full->has_spectra());
    EXPECT_FALSE(colours->has_spectra());
    std::mt19937_64 rng(7);
    std::vector<SkinParams> p;
    for (int i = 0; i < 64; ++i) p.push_back(testing::random_typical(rng));
    std::vector<ForwardColor> a(p.size()), b(p.size());
    full->colors(p.data(), p.size(), a.data());
    colours->colors(p.data(), p.size(), b.data());
    for (size_t i = 0; i < p.size(); ++i) {
        EXPECT_EQ(a[i].xyz, b[i].xyz) << i;
        EXPECT_EQ(a[i].lab, b[i].lab) << i;
        EXPECT_EQ(full->color(p[i]).rgb_linear, colours->color(p[i]).rgb_linear) << i;
    }
    // The inverse, bit for bit: in-gamut tones (posterior spread), occluded ones, and colours
    // off the gamut (the kNN fallback start and the kNN spread read the nodes' values).
    const InverseMap inv_full(full), inv_colours(colours);
    std::vector<Eigen::Vector3d> rgb;
    for (size_t i = 0; i < 24; ++i) rgb.push_back((i % 3 == 0 ? 0.6 : 1.0) * a[i].rgb_linear);
    for (const Eigen::Vector3d& c : {Eigen::Vector3d(0.1, 0.5, 0.1), Eigen::Vector3d(0.05, 0.1, 0.6),
                                     Eigen::Vector3d(1.5, 1.2, 1.0), Eigen::Vector3d(0.3, 0.3, 0.31),
                                     Eigen::Vector3d(-0.1, 0.2, 0.2), Eigen::Vector3d(0.002, 0.001, 0.0008)})
        rgb.push_back(c);
    for (size_t i = 0; i < rgb.size(); ++i) {
        const InverseResult x = inv_full.invert(rgb[i]), y = inv_colours.invert(rgb[i]);
        EXPECT_EQ(params_to_array(x.params), params_to_array(y.params)) << i;
        EXPECT_EQ(x.occlusion, y.occlusion) << i;
        EXPECT_EQ(x.residual_de00, y.residual_de00) << i;
        EXPECT_EQ(x.in_gamut, y.in_gamut) << i;
        EXPECT_EQ(x.uncertainty, y.uncertainty) << i;
        EXPECT_EQ(x.occlusion_uncertainty, y.occlusion_uncertainty) << i;
    }
}

TEST(ColourTable, AskingForASpectrumFailsClearly) {
    for (const std::string& path : {testing::maps_fixture().path, full_spectra_table_path()}) {
        SCOPED_TRACE(path);
        const auto table = load_colour_table(path);
        std::vector<float> node(table->wavelengths());
        expect_refused([&] { table->spectrum(0, node.data()); }, "SkinTable::spectrum");
        const ForwardMap f(table);  // constructs: the colours are all it checks then
        const SkinParams p{};
        std::vector<double> s(table->wavelengths());
        expect_refused([&] { f.spectrum(p, s.data()); }, "ForwardMap::spectrum");
        expect_refused([&] { f.spectrum(p); }, "ForwardMap::spectrum");
        expect_refused([&] { f.xyz_with(p, ColorMatcher(table->wavelengths_nm)); }, "ForwardMap::spectrum");
        std::vector<float> out(4 * table->wavelengths());
        std::vector<SkinParams> ps(4);
        expect_refused([&] { f.spectra(ps.data(), ps.size(), out.data()); }, "ForwardMap::spectra");
        // Written out it would be a table with empty spectra: refused, nothing written.
        testing::TempDir dir;
        expect_refused([&] { write_table(*table, dir.file("copy.h5")); }, "write_table");
        EXPECT_FALSE(std::filesystem::exists(dir.file("copy.h5")));
    }
}

}  // namespace
}  // namespace skinspace
