#pragma once
// Wavelength lists given on the command line or in a config:
//   "380:1000:2"      start:stop:step, nm, stop included when it falls on the grid
//   "450,550,650"     explicit list, nm, strictly increasing
// Throws std::invalid_argument naming the text and the expected form.
#include <string>
#include <vector>

namespace skinspace {

std::vector<double> parse_wavelengths_nm(const std::string& text);

// Uniform grid start..stop inclusive (stop must lie on the grid within 1e-9 nm).
std::vector<double> uniform_grid_nm(double start_nm, double stop_nm, double step_nm);

}  // namespace skinspace
