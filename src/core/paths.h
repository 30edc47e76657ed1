#pragma once
// Where the shipped config/ and lut/ are: $SKINSPACE_ROOT if set, else the source tree the
// binary was built from (compiled in). Thread-safe (reads the environment only).
#include <string>

namespace skinspace {

std::string root_dir();
std::string config_dir();           // root_dir()/config
std::string default_model_config(); // config/model.toml
std::string default_table_path();   // lut/default.h5
const char* version_string();       // "0.1.0+<git describe>"

}  // namespace skinspace
