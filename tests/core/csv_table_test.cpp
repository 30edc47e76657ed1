#include "core/csv_table.h"

#include <cmath>
#include <gtest/gtest.h>

namespace skinspace {
namespace {

CsvReadOptions gaps() { return CsvReadOptions{true, true}; }

TEST(CsvTable, ReadsHeaderCommentsAndGaps) {
    CsvTable t = parse_csv_table("# comment\nwavelength_nm,a,b\n400,0.1,\n410,0.2,0.3\n", "x.csv", gaps());
    ASSERT_EQ(t.names.size(), 3u);
    EXPECT_EQ(t.names[2], "b");
    EXPECT_EQ(t.x, (std::vector<double>{400, 410}));
    EXPECT_DOUBLE_EQ(t.columns[0][1], 0.2);
    EXPECT_TRUE(std::isnan(t.columns[1][0]));
    EXPECT_EQ(t.line_of_row[0], 3);
}

void expect_error(const std::string& text, const std::string& where, const std::string& what,
                  CsvReadOptions opt = CsvReadOptions{true, true}) {
    try {
        parse_csv_table(text, "f.csv", opt);
        FAIL() << "no error for:\n" << text;
    } catch (const std::runtime_error& e) {
        std::string m = e.what();
        EXPECT_EQ(m.rfind("f.csv:" + where + ":", 0), 0u) << m;
        EXPECT_NE(m.find(what), std::string::npos) << m;
    }
}

TEST(CsvTable, ErrorsNameFileLineAndColumn) {
    expect_error("", "1:1", "empty file");
    expect_error("# only\n", "1:1", "empty file");
    expect_error("wavelength_nm,a\n400,x1\n", "2:2", "'x1'");
    expect_error("wavelength_nm,a\n400,1\n400,2\n", "3:1", "does not increase");
    expect_error("wavelength_nm,a\n410,1\n400,2\n", "3:1", "does not increase");
    expect_error("wavelength_nm,a\n400,1,2\n", "2:3", "3 cells");
    expect_error("wavelength_nm,a,a\n", "1:3", "duplicate");
    expect_error("wavelength_nm,,b\n", "1:2", "empty column name");
    expect_error("wavelength_nm,a\n400,nan\n", "2:2", "not a finite number");
    expect_error("wavelength_nm,a\n400,\n", "2:2", "empty cell", CsvReadOptions{false, true});
    expect_error("wavelength_nm,a\n,1\n", "2:1", "empty");
    expect_error("wavelength_nm,a\n", "1:1", "no data rows");
}

TEST(CsvTable, MissingFileIsAnError) {
    EXPECT_THROW(read_csv_table("/nonexistent/dir/file.csv"), std::runtime_error);
}

}  // namespace
}  // namespace skinspace
