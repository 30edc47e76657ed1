// inspect_table summarises the standard errors from their 8-bit code counts: the same median
// (the value of rank n / 2) and maximum as from the decoded values, and the same verdict.
#include "table/table_info.h"

#include <algorithm>
#include <gtest/gtest.h>

#include "bake/bake.h"
#include "bake/table_fixtures.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

TEST(TableInfo, StderrSummaryEqualsTheDecodedValues) {
    testing::TempDir dir;
    BakeOptions o;
    o.output = dir.file("t.h5");
    o.progress = false;
    run_bake(testing::tiny_bake(1500, "420,560,700,940,1000", 3), o);
    const SkinTable full = read_table(o.output);
    std::vector<float> se = full.spectra_stderr;
    ASSERT_EQ(se.size(), full.nodes() * full.wavelengths());
    std::nth_element(se.begin(), se.begin() + long(se.size() / 2), se.end());
    const TableInfo info = inspect_table(o.output);
    ASSERT_TRUE(info.intact) << info.problem;
    EXPECT_EQ(info.stderr_median, double(se[se.size() / 2]));
    EXPECT_EQ(info.stderr_max, double(*std::max_element(full.spectra_stderr.begin(), full.spectra_stderr.end())));
    EXPECT_GT(info.stderr_max, 0);
    EXPECT_TRUE(info.table.spectra_loaded);
    EXPECT_EQ(info.table.coefficients, full.coefficients);
    EXPECT_EQ(verify_table(o.output), "");
    // A table without standard errors (an empty dataset): zeros, still intact.
    SkinTable none = full;
    none.spectra_stderr.clear();
    write_table(none, dir.file("none.h5"));
    const TableInfo n = inspect_table(dir.file("none.h5"));
    ASSERT_TRUE(n.intact) << n.problem;
    EXPECT_EQ(n.stderr_median, 0);
    EXPECT_EQ(n.stderr_max, 0);
}

}  // namespace
}  // namespace skinspace
