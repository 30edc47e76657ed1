#pragma once
// CIE standard colorimetric observers (colour-matching functions xbar, ybar, zbar), read from
// config/data: cie1931_2deg_cmf.csv and cie1964_10deg_cmf.csv (360-830 nm, 1 nm, dimensionless,
// ybar peak = 1; sources in config/data/SOURCES.md).
//
// Names (case-insensitive): "2" or "cie1931_2deg" (CIE 1931 2-degree, the default observer of
// MODEL.md), "10" or "cie1964_10deg" (CIE 1964 10-degree supplementary observer).
// Throws std::invalid_argument for an unknown name (listing the valid ones) and
// std::runtime_error "path:line:col: ..." when the data file is missing or malformed.
// Thread-safety: free functions with no shared state; an Observer is an immutable value.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace skinspace {

struct Observer {
    std::string key;   // canonical short name: "2" or "10"
    std::string name;  // "CIE 1931 2-degree" / "CIE 1964 10-degree"
    std::vector<double> wavelength_nm;  // 360..830 step 1
    std::vector<double> xbar, ybar, zbar;

    // (xbar, ybar, zbar) at a wavelength, linear between table rows, 0 outside 360-830 nm.
    Eigen::Vector3d at(double wavelength_nm) const;
};

// Canonical keys accepted by load_observer, for help texts: {"2", "10"}.
std::vector<std::string> observer_keys();

// Loads an observer by name from data_dir (default: config_dir() + "/data").
Observer load_observer(const std::string& name, const std::string& data_dir = "");

}  // namespace skinspace
