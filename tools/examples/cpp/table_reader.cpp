// Reads a table's grid and wavelengths (the table format alone: skinspace::table).
#include <cstdio>

#include <skinspace/core/paths.h>
#include <skinspace/table/table_io.h>

int main(int argc, char** argv) {
    const std::string path = argc > 1 ? argv[1] : skinspace::default_table_path();
    const skinspace::SkinTable t = skinspace::read_table(path);
    std::printf("%s: %zu nodes, %zu wavelengths %.0f-%.0f nm\n", path.c_str(), t.nodes(), t.wavelengths(),
                t.wavelengths_nm.front(), t.wavelengths_nm.back());
    return t.nodes() > 0 ? 0 : 1;
}
