#include "core/wavelength_grid.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace skinspace {
namespace {

double number(const std::string& s, const std::string& whole) {
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(v))
        throw std::invalid_argument("wavelengths '" + whole + "': '" + s +
                                    "' is not a number; use START:STOP:STEP (e.g. 380:1000:2) "
                                    "or a list (e.g. 450,550,650), in nm");
    return v;
}

}  // namespace

std::vector<double> uniform_grid_nm(double start_nm, double stop_nm, double step_nm) {
    if (!(step_nm > 0) || !(stop_nm >= start_nm))
        throw std::invalid_argument("wavelength grid " + std::to_string(start_nm) + ":" +
                                    std::to_string(stop_nm) + ":" + std::to_string(step_nm) +
                                    " needs step > 0 and stop >= start");
    std::vector<double> out;
    long n = std::lround(std::floor((stop_nm - start_nm) / step_nm + 1e-9));
    for (long i = 0; i <= n; ++i) out.push_back(start_nm + double(i) * step_nm);
    return out;
}

std::vector<double> parse_wavelengths_nm(const std::string& text) {
    std::vector<double> out;
    if (text.find(':') != std::string::npos) {
        std::vector<std::string> parts;
        std::stringstream ss(text);
        std::string p;
        while (std::getline(ss, p, ':')) parts.push_back(p);
        if (parts.size() != 3)
            throw std::invalid_argument("wavelengths '" + text +
                                        "': expected START:STOP:STEP in nm, e.g. 380:1000:2");
        out = uniform_grid_nm(number(parts[0], text), number(parts[1], text),
                              number(parts[2], text));
    } else {
        std::stringstream ss(text);
        std::string p;
        while (std::getline(ss, p, ',')) out.push_back(number(p, text));
        for (size_t i = 1; i < out.size(); ++i)
            if (!(out[i] > out[i - 1]))
                throw std::invalid_argument("wavelengths '" + text +
                                            "': the list must increase strictly");
    }
    if (out.empty()) throw std::invalid_argument("wavelengths '" + text + "': empty list");
    for (double w : out)
        if (!(w > 0))
            throw std::invalid_argument("wavelengths '" + text + "': " + std::to_string(w) +
                                        " nm is not positive");
    return out;
}

}  // namespace skinspace
