#include "color/observer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include "core/csv_table.h"
#include "core/paths.h"

namespace skinspace {
namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

}  // namespace

Eigen::Vector3d Observer::at(double nm) const {
    if (wavelength_nm.empty() || !(nm >= wavelength_nm.front()) || !(nm <= wavelength_nm.back()))
        return Eigen::Vector3d::Zero();
    // The tables are on a uniform 1 nm grid, so the row is found by arithmetic, not search.
    const double step = (wavelength_nm.back() - wavelength_nm.front()) / double(wavelength_nm.size() - 1);
    const double pos = (nm - wavelength_nm.front()) / step;
    size_t i = std::min(size_t(pos), wavelength_nm.size() - 2);
    const double t = pos - double(i);
    auto lerp = [&](const std::vector<double>& v) { return v[i] + t * (v[i + 1] - v[i]); };
    return {lerp(xbar), lerp(ybar), lerp(zbar)};
}

std::vector<std::string> observer_keys() { return {"2", "10"}; }

Observer load_observer(const std::string& name, const std::string& data_dir) {
    const std::string key = lower(name);
    Observer obs;
    std::string file;
    if (key == "2" || key == "cie1931_2deg") {
        obs.key = "2";
        obs.name = "CIE 1931 2-degree";
        file = "cie1931_2deg_cmf.csv";
    } else if (key == "10" || key == "cie1964_10deg") {
        obs.key = "10";
        obs.name = "CIE 1964 10-degree";
        file = "cie1964_10deg_cmf.csv";
    } else {
        throw std::invalid_argument("unknown observer '" + name +
                                    "'; valid: 2 (CIE 1931 2-degree, alias cie1931_2deg), "
                                    "10 (CIE 1964 10-degree, alias cie1964_10deg)");
    }
    const std::string dir = data_dir.empty() ? config_dir() + "/data" : data_dir;
    const CsvTable t = read_csv_table(dir + "/" + file);
    obs.wavelength_nm = t.x;
    obs.xbar = t.columns[t.column("xbar")];
    obs.ybar = t.columns[t.column("ybar")];
    obs.zbar = t.columns[t.column("zbar")];
    // Observer::at() relies on a uniform grid; the shipped tables are 1 nm. Refuse anything else
    // rather than interpolate wrongly.
    const double step = (t.x.back() - t.x.front()) / double(t.x.size() - 1);
    for (size_t i = 0; i < t.x.size(); ++i)
        if (std::abs(t.x[i] - (t.x.front() + double(i) * step)) > 1e-9)
            throw std::runtime_error(t.path + ":" + std::to_string(t.line_of_row[i]) +
                                     ":1: observer table must be on a uniform wavelength grid "
                                     "(found " + std::to_string(t.x[i]) + " nm)");
    return obs;
}

}  // namespace skinspace
