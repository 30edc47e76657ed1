#pragma once
// The inverse methods (RGB albedo -> skin parameters + occlusion), by name.
//
// The list below is the one registration point: a new method is a file
// src/inverse/<name>_inverter.cpp defining
//     std::unique_ptr<Inverter> make_<name>_inverter(const InverterSetup&, InverterTables);
// and one more X(<name>) here. The enum, parse / name, the factory (inverter.h) and every
// caller that lists the methods (CLI help and errors, the Python module) follow from it.
//   flann  kNN over the table colours + the staged Levenberg-Marquardt fit (InverseMap)
//   cache  trilinear lookup in the RGB-cube cache, the fit only where the cell is untrusted
//   mlp    the compact network's encoder (optionally the fit from its output)
// Thread-safety: pure functions.
#include <string>

#define SKINSPACE_INVERSE_METHODS(X) X(cache) X(flann) X(mlp)

namespace skinspace {

enum class InverseMethod {
#define SKINSPACE_METHOD_ENUM(name) name,
    SKINSPACE_INVERSE_METHODS(SKINSPACE_METHOD_ENUM)
#undef SKINSPACE_METHOD_ENUM
};

// "flann" -> InverseMethod::flann; throws std::invalid_argument "inverse method 'x' is not one
// of: cache, flann, mlp".
InverseMethod parse_inverse_method(const std::string& name);
const char* inverse_method_name(InverseMethod method);
// "cache, flann, mlp": the registered names in registration order (for help and errors).
std::string inverse_method_names();

}  // namespace skinspace
