#pragma once
// Progress on stderr for long runs (the bake). On a terminal one line is redrawn in place;
// otherwise (logs, CI) a line is printed at most every `log_interval_s` seconds and at the end.
// Shows done/total, the rate in units per second and the ETA. Thread-safe: `advance` may be
// called from any thread.
#include <chrono>
#include <mutex>
#include <string>

namespace skinspace {

class Progress {
public:
    Progress(std::string label, long total, std::string unit, bool enabled = true,
             double log_interval_s = 10.0);
    void advance(long n = 1);
    void finish();

private:
    void print(bool final);
    std::string m_label, m_unit;
    long m_total, m_done = 0, m_start_done = 0;
    bool m_enabled, m_tty;
    double m_log_interval_s;
    std::chrono::steady_clock::time_point m_start, m_last_print;
    std::mutex m_mutex;
};

}  // namespace skinspace
