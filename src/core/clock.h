#pragma once
// Wall-clock helpers for provenance and timing.
#include <chrono>
#include <ctime>
#include <string>

namespace skinspace {

// Current UTC time as ISO 8601, e.g. "2026-12-14T20:31:05Z".
inline std::string utc_now_iso8601() {
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

// Seconds elapsed since t0 (steady clock).
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace skinspace
