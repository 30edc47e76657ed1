// Issue 17's matrix, outputs and text inputs: every output kind (regular, symlink, device, FIFO,
// "-", /dev/stdout, directory, an input), every unbounded or odd input (/dev/zero, a FIFO with no
// writer, over a limit, BOM, quotes, stdin), each case asserting the exit code, one
// "skinspace: error:" line (or the stated output), the inputs' bytes unchanged, nothing left
// behind, and for the /dev/zero cases a peak RSS bound. Device nodes are made with mknod in the
// test's own directory (the suite runs as root in CI; without root those cases are skipped):
// /dev itself is only ever read (/dev/stdout).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <fstream>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <thread>

#include "support/safety.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::expect_one_line_error;
using testing::run_measured;
using testing::snapshot;

std::string q(const std::string& s) { return "'" + s + "'"; }

const char* kParams = "melanin,eumelanin_ratio,blood,oxygenation,thickness_um\n0.05,0.7,0.02,0.75,100\n0.1,0.5,0.05,0.6,80\n";

class FileSafety : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<testing::TempDir>();
        s_table = testing::bake_tiny_table(*s_dir);
        ASSERT_FALSE(s_table.empty());
        // The CLI's own footprint (shared libraries + start-up): RSS bounds are relative to it.
        s_baseline_kb = run_measured("--help", s_dir->path()).peak_rss_kb;  // start-up alone
        s_root = ::geteuid() == 0;
    }
    static void TearDownTestSuite() { s_dir.reset(); }
    void SetUp() override { std::ofstream(m_dir.file("p.csv")) << kParams; }
    std::string f(const std::string& name) const { return m_dir.file(name); }
    testing::MeasuredResult cli(const std::string& args, const std::string& env = "") {
        return run_measured(args, m_dir.path().string(), env);
    }
    std::string forward(const std::string& out) { return "forward --table " + q(s_table) + " --params-csv " + q(f("p.csv")) + " -o " + out; }
    bool make_node(const std::string& name, int major, int minor) {
        return s_root && ::mknod(f(name).c_str(), S_IFCHR | 0666, makedev(major, minor)) == 0;
    }
    // The directory holds exactly `before` plus `added` (names whose content may be anything).
    void expect_only(const std::map<std::string, std::string>& before, const std::vector<std::string>& added,
                     const std::string& what) {
        auto after = snapshot(m_dir.path().string());
        for (const auto& name : added) after.erase(name);
        EXPECT_EQ(after, before) << what << ": inputs changed, or a file / temporary was left";
    }
    static std::unique_ptr<testing::TempDir> s_dir;
    static std::string s_table;
    static long s_baseline_kb;
    static bool s_root;
    testing::TempDir m_dir;
};
std::unique_ptr<testing::TempDir> FileSafety::s_dir;
std::string FileSafety::s_table;
long FileSafety::s_baseline_kb = 0;
bool FileSafety::s_root = false;

TEST_F(FileSafety, DeviceNodesAreWrittenThroughNeverReplaced) {
    if (!make_node("null", 1, 3) || !make_node("full", 1, 7)) GTEST_SKIP() << "mknod needs root";
    const auto before = snapshot(m_dir.path().string());
    auto r = cli(forward(q(f("null"))));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = cli(forward(q(f("full"))));
    expect_one_line_error(r, "No space left on device", "-o a full device");
    expect_only(before, {}, "device outputs");  // both still character devices, nothing added
    EXPECT_TRUE(fs::is_character_file(f("null")) && fs::is_character_file(f("full")));
}

TEST_F(FileSafety, StdoutDashAndDevStdoutStreamTheCsv) {
    const auto before = snapshot(m_dir.path().string());
    for (const std::string out : {"-", "/dev/stdout"}) {
        auto r = cli(forward(out));
        EXPECT_EQ(r.exit_code, 0) << out << ": " << r.err;
        EXPECT_EQ(r.out.rfind("melanin,eumelanin_ratio", 0), 0u) << out << ": " << r.out;
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << out;
    }
    expect_only(before, {}, "stdout outputs");
    EXPECT_TRUE(fs::is_symlink("/dev/stdout") || !fs::exists("/dev/stdout"));
}

TEST_F(FileSafety, AFifoOutputIsStreamedIntoAndStaysAFifo) {
    ASSERT_EQ(::mkfifo(f("out.fifo").c_str(), 0644), 0);
    std::string got;
    std::thread reader([&] { got = testing::slurp(f("out.fifo")); });  // blocks until the writer opens
    auto r = cli(forward(q(f("out.fifo"))));
    reader.join();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(got.rfind("melanin,", 0), 0u) << got;
    EXPECT_TRUE(fs::is_fifo(f("out.fifo")));
}

TEST_F(FileSafety, ASymlinkKeepsItsLinkAndItsTargetIsReplaced) {
    std::ofstream(f("target.csv")) << "old\n";
    fs::create_symlink("target.csv", f("link.csv"));
    fs::create_symlink("new_target.csv", f("dangling.csv"));
    auto r = cli(forward(q(f("link.csv"))));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = cli(forward(q(f("dangling.csv"))));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(f("link.csv")) && fs::is_symlink(f("dangling.csv")));
    EXPECT_EQ(testing::slurp(f("target.csv")).rfind("melanin,", 0), 0u);
    EXPECT_EQ(testing::slurp(f("new_target.csv")).rfind("melanin,", 0), 0u);
    for (const auto& e : fs::directory_iterator(m_dir.path()))
        EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST_F(FileSafety, AnOutputThatIsAnInputIsRefusedBeforeAnyWork) {
    fs::create_symlink("p.csv", f("alias.csv"));
    fs::create_hard_link(f("p.csv"), f("hard.csv"));
    fs::copy_file(s_table, f("t.h5"));
    const auto before = snapshot(m_dir.path().string());
    const std::string table = " --table " + q(f("t.h5"));
    const std::pair<std::string, std::string> cases[] = {
        {forward(q(f("p.csv"))), "is the same file as input"},
        {forward(q(f("alias.csv"))), "is the same file as input"},
        {forward(q(f("hard.csv"))), "is the same file as input"},
        {"forward --params-csv " + q(f("p.csv")) + table + " -o " + q(f("t.h5")), "same file as input"},
        {"build-cache --resolution 4" + table + " -o " + q(f("t.h5")), "same file as input"},
        {"train-mlp" + table + " -o " + q(f("t.h5")), "same file as input"},
        {"invert --rgb-csv " + q(f("p.csv")) + table + " -o " + q(f("p.csv")), "same file as input"},
        {"forward --params-csv " + q(f("p.csv")) + table + " -o " + q(m_dir.path().string()), "is a directory"},
    };
    for (const auto& [args, needle] : cases) expect_one_line_error(cli(args), needle, args);
    expect_only(before, {}, "refused outputs");
}

TEST_F(FileSafety, StaleTemporariesOfDeadRunsAreRemovedOnTheNextWrite) {
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    ::waitpid(dead, nullptr, 0);  // reaped: no process has this pid now
    const std::string stale = f("out.csv.tmp." + std::to_string(dead) + ".0");
    const std::string live = f("out.csv.tmp." + std::to_string(::getpid()) + ".7");  // ours: alive
    const std::string other = f("out.csv.tmp.notapid");
    for (const auto& p : {stale, live, other}) std::ofstream(p) << "x";
    auto r = cli(forward(q(f("out.csv"))));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(live) && fs::exists(other));
}

TEST_F(FileSafety, DevZeroStopsAtTheFirstChunkForEveryCsvInput) {
    if (!make_node("zero", 1, 5)) GTEST_SKIP() << "mknod needs root";
    const auto before = snapshot(m_dir.path().string());
    const std::string z = q(f("zero")), t = " --table " + q(s_table);
    for (const std::string& args : {"color " + z, "forward --params-csv " + z + t + " -o " + q(f("o.csv")),
                                    "invert --rgb-csv " + z + t + " -o " + q(f("o.csv")),
                                    "bake --quiet --config " + z + " -o " + q(f("o.h5"))}) {
        const auto r = cli(args);
        expect_one_line_error(r, "not a text file (a NUL byte at offset 0)", args);
        // The reader holds one 64 KiB chunk; 64 MB over the CLI's own start-up footprint is far
        // below what an unbounded read reaches before it is noticed (GBs within seconds).
        EXPECT_LT(r.peak_rss_kb, s_baseline_kb + 64 * 1024) << args;
#if !defined(__SANITIZE_ADDRESS__)
        // Issue 17's bound: under 100 MB all told (it grew to 6.2 GB before the limits). Not
        // under ASan, whose shadow memory and quarantine add tens of MB to any run; the bound
        // above, relative to the CLI's own start-up, still holds there.
        EXPECT_LT(r.peak_rss_kb, 100 * 1024) << args;
#endif
    }
    expect_only(before, {}, "/dev/zero inputs");
}

TEST_F(FileSafety, BinaryInputsMustBeRegularFiles) {
    if (!make_node("zero", 1, 5)) GTEST_SKIP() << "mknod needs root";
    fs::copy_file(s_table, f("t.h5"));
    fs::create_symlink("zero", f("t.h5.cache"));  // a cache symlinked to /dev/zero
    auto before = snapshot(m_dir.path().string());
    const std::string p = " --params-csv " + q(f("p.csv")) + " -o " + q(f("o.csv"));
    for (const std::string& args : {"forward --table " + q(f("zero")) + p,
                                    "forward --method mlp --mlp " + q(f("zero")) + " --table " + q(s_table) + p}) {
        const auto r = cli(args);
        expect_one_line_error(r, "is not a regular file", args);
        EXPECT_LT(r.peak_rss_kb, s_baseline_kb + 64 * 1024) << args;
    }
    // An unusable cache is a note, and the CSV path goes on with flann (it never builds one).
    std::ofstream(f("rgb.csv")) << "r,g,b\n0.4,0.25,0.18\n";
    const std::string args = "invert --rgb-csv " + q(f("rgb.csv")) + " --table " + q(f("t.h5")) + " -o -";
    const auto r = cli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("is not a regular file"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("using --method flann"), std::string::npos) << r.err;
    before["rgb.csv"] = testing::slurp(f("rgb.csv"));
    expect_only(before, {}, "non-regular binary inputs");
}

TEST_F(FileSafety, AFifoWithNoWriterFailsInsteadOfHanging) {
    ASSERT_EQ(::mkfifo(f("in.fifo").c_str(), 0644), 0);
    expect_one_line_error(cli("color " + q(f("in.fifo"))), "no writer", "FIFO input");
}

TEST_F(FileSafety, LimitsAreNamedAndRaisedByTheirVariable) {
    std::string big = "wavelength_nm,a\n";
    for (int nm = 380; nm <= 780; ++nm) big += std::to_string(nm) + ",0.5\n";  // ~3.6 KB
    std::ofstream(f("s.csv")) << big;
    const auto r = cli("color " + q(f("s.csv")), "SKINSPACE_MAX_CSV_MB=0.001");
    expect_one_line_error(r, "over the limit of 1048 bytes; raise it with $SKINSPACE_MAX_CSV_MB", "CSV over its limit");
    EXPECT_EQ(cli("color " + q(f("s.csv")), "SKINSPACE_MAX_CSV_MB=1").exit_code, 0);
    expect_one_line_error(cli("color " + q(f("s.csv")), "SKINSPACE_MAX_CSV_MB=lots"), "is not a positive number",
                          "malformed limit");
}

TEST_F(FileSafety, StdinBomAndQuotedCsvFieldsAreRead) {
    std::ofstream(f("bom.csv")) << "\xEF\xBB\xBF" << kParams;
    std::ofstream(f("quoted.csv")) << "\"melanin\",\"eumelanin_ratio\",blood,\"oxygenation\",thickness_um\n"
                                   << "\"0.05\",0.7,0.02,0.75,\"100\"\n";
    const std::string t = " --table " + q(s_table) + " -o -";
    for (const std::string& in : {f("bom.csv"), f("quoted.csv")}) {
        const auto r = cli("forward --params-csv " + q(in) + t);
        EXPECT_EQ(r.exit_code, 0) << in << ": " << r.err;
        EXPECT_EQ(r.out.rfind("melanin,eumelanin_ratio,blood", 0), 0u) << r.out;
    }
    const auto r = cli("forward --params-csv -" + t + " < " + q(f("p.csv")));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;
    const auto c = cli("color - < " + q(f("p.csv")));  // wrong CSV, but read from stdin: its error names <stdin>
    EXPECT_NE(c.err.find("<stdin>"), std::string::npos) << c.err;
}

TEST_F(FileSafety, ColorRowsOfHugeValuesStayWholeAndOutOfRangeReflectanceIsWarned) {
    std::ofstream(f("s.csv")) << "wavelength_nm,a,b\n400,1e308,0.5\n500,1e308,0.5\n600,0.5,-0.2\n700,0.5,0.5\n";
    const auto r = cli("color " + q(f("s.csv")));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;  // header + 2 rows, none glued
    EXPECT_NE(r.out.find("\nb,"), std::string::npos);
    EXPECT_NE(r.err.find("2 reflectance value(s) outside [0, 1]"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1 reflectance value(s) outside [0, 1]"), std::string::npos) << r.err;
}

TEST_F(FileSafety, SimulateRefusesANegativeWalkCount) {
    expect_one_line_error(cli("simulate --melanin 0.05 --eumelanin-ratio 0.7 --blood 0.02 --oxygenation 0.75 "
                              "--thickness-um 100 --wavelengths 500 --walks -1"),
                          "--walks -1 is out of range", "--walks -1", testing::kUsageError);
}

TEST_F(FileSafety, ForwardSpectrumIsWrittenInBlocksWithOneHeader) {
    std::string big = "melanin,eumelanin_ratio,blood,oxygenation,thickness_um\n";
    for (int i = 0; i < 5000; ++i) big += std::to_string(0.01 + 0.0001 * i) + ",0.7,0.02,0.75,100\n";  // > 1 block
    std::ofstream(f("big.csv")) << big;
    const auto r = cli("forward --spectrum --table " + q(s_table) + " --params-csv " + q(f("big.csv")) + " -o " + q(f("o.csv")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(f("o.csv"));
    std::string header, line;
    std::getline(in, header);
    const auto commas = std::count(header.begin(), header.end(), ',');
    int rows = 0;
    while (std::getline(in, line)) {
        ++rows;
        ASSERT_EQ(std::count(line.begin(), line.end(), ','), commas) << "row " << rows;
        ASSERT_NE(line.rfind("melanin", 0), 0u) << "a second header at row " << rows;
    }
    EXPECT_EQ(rows, 5000);
}

// The MLP decoder's output streams in the same blocks (kForwardCsvRows = 4096 rows): 4 blocks
// need no more memory than one. Holding the whole output (as before) costs ~9 MB a 1000 rows
// with the shipped 311 wavelengths: 16384 rows were +106 MB over 4096 rows, streamed +14 MB.
// Release only: ASan's quarantine keeps every freed block resident (up to 256 MB), and the test
// takes ~20 s there.
TEST_F(FileSafety, ForwardMlpSpectrumIsStreamedInBoundedMemory) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "peak RSS of freed blocks is not meaningful under ASan (quarantine)";
#endif
    constexpr long kSlackKb = 32 * 1024;  // allocator slack between one block and several
    auto params = [&](const std::string& name, int rows) {
        std::string text = "melanin,eumelanin_ratio,blood,oxygenation,thickness_um\n";
        for (int i = 0; i < rows; ++i) text += std::to_string(0.01 + 0.0004 * (i % 1000)) + ",0.7,0.02,0.75,100\n";
        std::ofstream(f(name)) << text;
    };
    params("one_block.csv", 4096);
    params("four_blocks.csv", 4 * 4096);
    const std::string table = q(testing::root() + "/lut/default.h5");
    const auto one = cli("forward --method mlp --spectrum --table " + table + " --params-csv " + q(f("one_block.csv")) +
                         " -o " + q(f("one.csv")));
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const auto four = cli("forward --method mlp --spectrum --table " + table + " --params-csv " +
                           q(f("four_blocks.csv")) + " -o " + q(f("four.csv")));
    ASSERT_EQ(four.exit_code, 0) << four.err;
    EXPECT_LT(four.peak_rss_kb, one.peak_rss_kb + kSlackKb) << "one block " << one.peak_rss_kb << " KB";
    std::ifstream in(f("four.csv"));
    std::string header, line;
    std::getline(in, header);
    const auto commas = std::count(header.begin(), header.end(), ',');
    EXPECT_GT(commas, 300) << "a spectrum column per wavelength";
    int rows = 0;
    while (std::getline(in, line)) {
        ++rows;
        ASSERT_EQ(std::count(line.begin(), line.end(), ','), commas) << "row " << rows;
    }
    EXPECT_EQ(rows, 4 * 4096);
}

}  // namespace
}  // namespace skinspace
