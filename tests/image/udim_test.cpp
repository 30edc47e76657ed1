#include "image/udim.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/temp_dir.h"

namespace skinspace {
namespace {

void touch(const std::string& p) { std::ofstream(p) << "x"; }

TEST(Udim, PatternsExpandToTheMatchingFilesInTileOrder) {
    testing::TempDir d;
    for (const char* f : {"face.1002.exr", "face.1001.exr", "face.1011.exr", "face.0999.exr", "face.1001.tif",
                          "face.u2_v1.exr", "face.u1_v2.exr", "face.u1_v1.exr", "plate.0007.exr", "plate.0012.exr"})
        touch(d.file(f));
    auto in = expand_inputs({d.file("face.<UDIM>.exr")});
    ASSERT_EQ(in.size(), 3u);  // 0999 is no UDIM; .tif is another pattern
    EXPECT_EQ(in[0].tile, "1001");
    EXPECT_EQ(in[1].tile, "1002");
    EXPECT_EQ(in[2].tile, "1011");
    in = expand_inputs({d.file("face.<UVTILE>.exr")});
    ASSERT_EQ(in.size(), 3u);
    EXPECT_EQ(in[0].tile, "u1_v1");
    EXPECT_EQ(in[1].tile, "u2_v1");  // UDIM order: v, then u
    EXPECT_EQ(in[2].tile, "u1_v2");
    EXPECT_EQ(expand_inputs({d.file("plate.%04d.exr")}).size(), 2u);
    EXPECT_EQ(expand_inputs({d.file("plate.####.exr")}).size(), 2u);
    EXPECT_EQ(expand_inputs({d.file("plain.exr")}).at(0).path, d.file("plain.exr"));
    EXPECT_THROW(expand_inputs({d.file("none.<UDIM>.exr")}), std::runtime_error);
    EXPECT_THROW(expand_inputs({d.file("face.1001.exr"), d.file("face.<UDIM>.exr")}), std::invalid_argument);
}

TEST(Udim, OutputsTakeTheTileTheStemOrAFolderAndMustDiffer) {
    testing::TempDir d;
    touch(d.file("a.1001.exr"));
    touch(d.file("a.1002.exr"));
    const auto in = expand_inputs({d.file("a.<UDIM>.exr")});
    EXPECT_EQ(output_paths(d.file("m.<UDIM>.exr"), in, "_maps.exr")[1], d.file("m.1002.exr"));
    EXPECT_EQ(output_paths(d.file("m.%04d.exr"), in, "_maps.exr")[0], d.file("m.1001.exr"));
    EXPECT_EQ(output_paths(d.file("{stem}_maps.exr"), in, "_maps.exr")[0], d.file("a.1001_maps.exr"));
    EXPECT_EQ(output_paths(d.path().string() + "/", in, "_maps.exr")[1], d.file("a.1002_maps.exr"));
    EXPECT_THROW(output_paths(d.file("one.exr"), in, "_maps.exr"), std::invalid_argument);
    const std::vector<BatchInput> plain = {{d.file("x.exr"), d.file("x.exr"), "", ""}};
    EXPECT_EQ(output_paths(d.file("one.exr"), plain, "_maps.exr")[0], d.file("one.exr"));
    EXPECT_THROW(output_paths(d.file("m.<UDIM>.exr"), plain, "_maps.exr"), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
