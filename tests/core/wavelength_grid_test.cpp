#include "core/wavelength_grid.h"

#include <gtest/gtest.h>

#include "core/tabulated.h"

namespace skinspace {
namespace {

TEST(WavelengthGrid, ParsesRangesAndLists) {
    auto g = parse_wavelengths_nm("380:1000:2");
    ASSERT_EQ(g.size(), 311u);
    EXPECT_DOUBLE_EQ(g.front(), 380);
    EXPECT_DOUBLE_EQ(g.back(), 1000);
    EXPECT_EQ(parse_wavelengths_nm("450,550,650"), (std::vector<double>{450, 550, 650}));
    EXPECT_EQ(parse_wavelengths_nm("400:1000:50").size(), 13u);
}

TEST(WavelengthGrid, RejectsMalformedText) {
    for (const char* bad : {"", "400:500", "a:b:c", "500,400", "400:500:0", "500:400:10", "-5", "450,,550"})
        EXPECT_THROW(parse_wavelengths_nm(bad), std::invalid_argument) << bad;
}

TEST(Tabulated, InterpolatesLinearlyAndIsZeroOutside) {
    Tabulated t({400, 410, 420}, {1, 3, 2});
    EXPECT_DOUBLE_EQ(t(400), 1);
    EXPECT_DOUBLE_EQ(t(405), 2);
    EXPECT_DOUBLE_EQ(t(420), 2);
    EXPECT_DOUBLE_EQ(t(415), 2.5);
    EXPECT_DOUBLE_EQ(t(399), 0);
    EXPECT_DOUBLE_EQ(t(421), 0);
    EXPECT_THROW(Tabulated({1, 1}, {0, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
