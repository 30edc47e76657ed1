#include "core/progress.h"

#include <cstdio>
#include <unistd.h>

namespace skinspace {

Progress::Progress(std::string label, long total, std::string unit, bool enabled, double log_interval_s)
    : m_label(std::move(label)), m_unit(std::move(unit)), m_total(total), m_enabled(enabled),
      m_tty(::isatty(2) == 1), m_log_interval_s(log_interval_s),
      m_start(std::chrono::steady_clock::now()), m_last_print(m_start) {}

void Progress::advance(long n) {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_done += n;
    auto now = std::chrono::steady_clock::now();
    double since = std::chrono::duration<double>(now - m_last_print).count();
    if (m_enabled && m_done < m_total && since >= (m_tty ? 0.2 : m_log_interval_s)) {
        m_last_print = now;
        print(false);
    }
}

void Progress::finish() {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_enabled) print(true);
}

void Progress::print(bool final) {
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    double rate = elapsed > 0 ? double(m_done) / elapsed : 0;
    double eta = rate > 0 ? double(m_total - m_done) / rate : 0;
    char line[256];
    std::snprintf(line, sizeof line, "%s: %ld/%ld %s (%.0f%%), %.3g %s/s, elapsed %.0f s, ETA %.0f s",
                  m_label.c_str(), m_done, m_total, m_unit.c_str(),
                  m_total ? 100.0 * double(m_done) / double(m_total) : 100.0, rate, m_unit.c_str(),
                  elapsed, eta);
    if (m_tty)
        std::fprintf(stderr, "\r%s\033[K%s", line, final ? "\n" : "");
    else
        std::fprintf(stderr, "%s\n", line);
    std::fflush(stderr);
}

}  // namespace skinspace
