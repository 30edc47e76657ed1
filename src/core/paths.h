#pragma once
// Where the shipped data (config/, lut/, tools/report/) is, found at run time:
//   1. $SKINSPACE_ROOT when set (a source checkout or any folder with that layout);
//   2. <dir>/share/skinspace for the nearest <dir> above the file that holds this code (the
//      executable, or the Python extension module) that has one with config/model.toml: an
//      install prefix (<prefix>/bin/skinspace, <prefix>/lib/python3/dist-packages/skinspace/),
//      or a build tree (the build links <build>/share/skinspace/* to the source's folders);
//   3. the install prefix's data folder (<prefix>/share/skinspace, compiled in), for programs
//      that link the static libraries from anywhere else.
// Nothing points into the source tree the library was built from. Thread-safe (the answer is
// computed once).
#include <string>

namespace skinspace {

std::string root_dir();
std::string config_dir();           // root_dir()/config
std::string default_model_config(); // config/model.toml
std::string default_table_path();   // lut/default.h5
const char* version_string();       // "0.1.0+<git describe>"

}  // namespace skinspace
