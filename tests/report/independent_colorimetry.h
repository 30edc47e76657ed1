#pragma once
// An independent CIE colorimetry for the report tests: reads config/data's CMF and illuminant
// CSVs with its own parser and sums by the CIE 15 5-nm rule in plain loops (no ColorMatcher,
// no cielab.cpp), so the reports' numbers are checked against a second implementation.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace skinspace::testing {

class IndependentColorimetry {
public:
    explicit IndependentColorimetry(const std::string& data_dir) {
        const auto cmf = read(data_dir + "/cie1931_2deg_cmf.csv");
        for (size_t i = 0; i < cmf.at("wavelength_nm").size(); ++i) {
            const int nm = int(std::lround(cmf.at("wavelength_nm")[i]));
            m_cmf[nm] = Eigen::Vector3d(cmf.at("xbar")[i], cmf.at("ybar")[i], cmf.at("zbar")[i]);
        }
        m_ill = read(data_dir + "/cie_illuminants.csv");
    }

    // Reflectance given at (wl, r) points, linear between them, held beyond the ends.
    static double at(const std::vector<double>& wl, const std::vector<double>& r, double x) {
        if (x <= wl.front()) return r.front();
        if (x >= wl.back()) return r.back();
        size_t i = 1;
        while (wl[i] < x) ++i;
        const double t = (x - wl[i - 1]) / (wl[i] - wl[i - 1]);
        return r[i - 1] + t * (r[i] - r[i - 1]);
    }

    Eigen::Vector3d xyz(const std::vector<double>& wl, const std::vector<double>& r, const std::string& ill) const {
        const std::vector<double>& s = m_ill.at(ill);
        const std::vector<double>& sw = m_ill.at("wavelength_nm");
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        double norm = 0;
        for (size_t k = 0; k < sw.size(); ++k) {
            const int nm = int(std::lround(sw[k]));
            const Eigen::Vector3d& c = m_cmf.at(nm);
            sum += at(wl, r, nm) * s[k] * c;
            norm += s[k] * c[1];
        }
        return sum / norm;
    }
    Eigen::Vector3d white(const std::string& ill) const {
        const std::vector<double>& sw = m_ill.at("wavelength_nm");
        return xyz({sw.front(), sw.back()}, {1.0, 1.0}, ill);
    }
    // CIE 15 CIELAB with the exact (6/29) constants.
    static Eigen::Vector3d lab(const Eigen::Vector3d& xyz, const Eigen::Vector3d& white) {
        auto f = [](double t) {
            const double d = 6.0 / 29.0;
            return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
        };
        const double fx = f(xyz[0] / white[0]), fy = f(xyz[1] / white[1]), fz = f(xyz[2] / white[2]);
        return Eigen::Vector3d(116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz));
    }

private:
    static std::map<std::string, std::vector<double>> read(const std::string& path) {
        std::ifstream in(path);
        if (!in) throw std::runtime_error("cannot open " + path);
        std::vector<std::string> names;
        std::map<std::string, std::vector<double>> cols;
        for (std::string line; std::getline(in, line);) {
            if (line.empty() || line[0] == '#') continue;
            std::vector<std::string> cells;
            std::stringstream ss(line);
            for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
            if (names.empty()) {
                names = cells;
                continue;
            }
            for (size_t i = 0; i < cells.size() && i < names.size(); ++i) cols[names[i]].push_back(std::stod(cells[i]));
        }
        return cols;
    }
    std::map<int, Eigen::Vector3d> m_cmf;
    std::map<std::string, std::vector<double>> m_ill;
};

}  // namespace skinspace::testing
