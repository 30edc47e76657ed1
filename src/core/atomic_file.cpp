#include "core/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <unistd.h>
#include <utility>

namespace skinspace {

namespace {

// Temporaries in flight, removed by the SIGINT / SIGTERM / SIGHUP handler so that Ctrl-C or a
// kill leaves no half-written file behind (the output itself is only ever renamed into place).
// Fixed slots of plain char arrays: the handler may only use async-signal-safe calls (unlink).
constexpr int kSlots = 32;
constexpr size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
std::atomic<int> g_used[kSlots];

extern "C" void remove_temporaries_and_reraise(int sig) {
    for (int i = 0; i < kSlots; ++i)
        if (g_used[i].load() == 2) ::unlink(g_paths[i]);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void install_handlers_once() {
    static std::atomic<bool> installed{false};
    if (installed.exchange(true)) return;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction old {};
        ::sigaction(sig, nullptr, &old);
        if (old.sa_handler != SIG_DFL) continue;  // someone else handles it (or ignores it)
        struct sigaction sa {};
        sa.sa_handler = remove_temporaries_and_reraise;
        sigemptyset(&sa.sa_mask);
        ::sigaction(sig, &sa, nullptr);
    }
}

// Registers `path`; returns the slot or -1 when all are taken (then only exceptions clean up).
int register_temporary(const std::string& path) {
    if (path.size() >= kPathMax) return -1;
    install_handlers_once();
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (g_used[i].compare_exchange_strong(expected, 1)) {
            std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
            g_used[i].store(2);
            return i;
        }
    }
    return -1;
}

void unregister_temporary(int slot) {
    if (slot >= 0) g_used[slot].store(0);
}

}  // namespace

std::string temporary_path_for(const std::string& path) {
    static std::atomic<int> counter{0};
    return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

AtomicOutput::AtomicOutput(std::string path)
    : m_path(std::move(path)), m_tmp(temporary_path_for(m_path)), m_slot(register_temporary(m_tmp)) {}

AtomicOutput::~AtomicOutput() {
    if (!m_done) std::remove(m_tmp.c_str());
    unregister_temporary(m_slot);
}

void AtomicOutput::commit() {
    if (m_done) return;
    m_done = true;  // from here on, success or failure, the temporary is dealt with below
    try {
        int fd = ::open(m_tmp.c_str(), O_RDONLY);
        if (fd < 0)
            throw std::runtime_error("cannot reopen temporary output '" + m_tmp + "': " + std::strerror(errno));
        bool ok = ::fsync(fd) == 0;
        int err = errno;
        ::close(fd);
        if (!ok) throw std::runtime_error("cannot flush '" + m_tmp + "': " + std::strerror(err) + " (disk full?)");
        if (std::rename(m_tmp.c_str(), m_path.c_str()) != 0)
            throw std::runtime_error("cannot move output into place at '" + m_path + "': " + std::strerror(errno));
    } catch (...) {
        std::remove(m_tmp.c_str());
        throw;
    }
}

void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
    AtomicOutput out(path);
    write(out.temp_path());  // on a throw, ~AtomicOutput removes the temporary
    out.commit();
}

void write_file_atomically(const std::string& path, const std::string& content) {
    write_atomically(path, [&](const std::string& tmp) {
        FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f)
            throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno) +
                                     " (check that the directory exists and is writable)");
        size_t n = std::fwrite(content.data(), 1, content.size(), f);
        int err = errno;
        bool closed = std::fclose(f) == 0;
        if (n != content.size() || !closed)
            throw std::runtime_error("cannot write '" + path + "': " + std::strerror(err) +
                                     " (disk full?)");
    });
}

}  // namespace skinspace
