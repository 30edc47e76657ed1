#include "color/illuminant.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "core/csv_table.h"
#include "core/paths.h"

namespace skinspace {
namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

CsvTable read_illuminant_table(const std::string& data_dir) {
    const std::string dir = data_dir.empty() ? config_dir() + "/data" : data_dir;
    return read_csv_table(dir + "/cie_illuminants.csv");
}

}  // namespace

double Illuminant::at(double nm) const {
    if (wavelength_nm.empty() || !(nm >= wavelength_nm.front()) || !(nm <= wavelength_nm.back()))
        return 0.0;
    if (nm == wavelength_nm.back()) return relative_power.back();
    auto it = std::upper_bound(wavelength_nm.begin(), wavelength_nm.end(), nm);
    size_t i = it == wavelength_nm.end() ? wavelength_nm.size() - 2 : size_t(it - wavelength_nm.begin()) - 1;
    i = std::min(i, wavelength_nm.size() - 2);
    const double t = (nm - wavelength_nm[i]) / (wavelength_nm[i + 1] - wavelength_nm[i]);
    // At a table row t == 0 exactly, so tabulated values come back unchanged (the 5 nm CIE sum
    // depends on that).
    return relative_power[i] + t * (relative_power[i + 1] - relative_power[i]);
}

std::vector<std::string> illuminant_names(const std::string& data_dir) {
    const CsvTable t = read_illuminant_table(data_dir);
    return std::vector<std::string>(t.names.begin() + 1, t.names.end());
}

Illuminant load_illuminant(const std::string& name, const std::string& data_dir) {
    const CsvTable t = read_illuminant_table(data_dir);
    for (size_t j = 1; j < t.names.size(); ++j) {
        if (lower(t.names[j]) != lower(name)) continue;
        Illuminant ill;
        ill.name = t.names[j];
        ill.wavelength_nm = t.x;
        ill.relative_power = t.columns[j - 1];
        if (ill.wavelength_nm.size() < 2)
            throw std::runtime_error(t.path + ": illuminant table needs at least 2 rows");
        return ill;
    }
    std::string valid;
    for (size_t j = 1; j < t.names.size(); ++j) valid += (j > 1 ? ", " : "") + t.names[j];
    throw std::invalid_argument("unknown illuminant '" + name + "'; valid: " + valid + " (from " +
                                t.path + ")");
}

}  // namespace skinspace
