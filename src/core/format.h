#pragma once
// Numbers in error and progress messages: shortest "%g"-style text ("400", not "400.000000"),
// `significant` digits. Thread-safe (no shared state).
#include <cstdio>
#include <string>

namespace skinspace {

inline std::string format_number(double v, int significant = 6) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", significant, v);
    return buf;
}

}  // namespace skinspace
