// libFuzzer target: the table loader (table/table_io.h read_table, which verify_table and
// every command that opens a table go through) on arbitrary bytes. Refusing a file with a
// std::exception is the expected outcome; a crash, sanitizer report, hang or runaway
// allocation is a bug. Seeds: tests/fuzz/table_loader/seeds (small valid tables).
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_support.h"
#include "table/table_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = skinspace::fuzz::scratch_path("table.h5");
    skinspace::fuzz::write_file(path, data, size);
    try {
        skinspace::SkinTable t = skinspace::read_table(path);
        // A table that loads must be usable: decode every spectrum once.
        std::vector<float> s(t.wavelengths());
        for (size_t n = 0; n < t.nodes(); ++n) t.spectrum(n, s.data());
    } catch (const std::exception&) {
    }
    return 0;
}
