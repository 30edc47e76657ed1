#include "core/atomic_file.h"
#include "core/output_policy.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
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

// Writes all of [data, data + n) to fd; false with errno set on failure (EINTR retried).
bool write_all(int fd, const char* data, size_t n) {
    while (n > 0) {
        const ssize_t k = ::write(fd, data, n);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return false;
        data += k;
        n -= size_t(k);
    }
    return true;
}

// Opens a write-through target: the descriptor it names, or the node itself without O_CREAT /
// O_TRUNC (a device or FIFO is never created or replaced). The caller closes what it opened.
int open_through(const OutputTarget& t, bool& owned) {
    owned = t.fd < 0;
    const int fd = owned ? ::open(t.path.c_str(), O_WRONLY | O_CLOEXEC) : t.fd;
    if (fd < 0)
        throw std::runtime_error("cannot write '" + t.requested + "': " + std::strerror(errno) +
                                 " (a device, FIFO or stream output is written through, never created)");
    return fd;
}

void write_through(const OutputTarget& t, const char* data, size_t n) {
    bool owned = false;
    const int fd = open_through(t, owned);
    const bool ok = write_all(fd, data, n);
    const int err = errno;
    if (owned) ::close(fd);
    if (!ok) throw std::runtime_error("cannot write '" + t.requested + "': " + std::strerror(err));
}

// Write-through spools live in $TMPDIR as "skinspace-spool.tmp.<pid>.<n>" (the temporaries'
// naming, so a killed run's spool is recognised and removed like any stale temporary).
std::string spool_base() {
    std::error_code ec;
    std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
    if (ec) dir = "/tmp";
    return (dir / "skinspace-spool").string();
}

}  // namespace

std::string temporary_path_for(const std::string& path) {
    static std::atomic<int> counter{0};
    return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

AtomicOutput::AtomicOutput(std::string path) {
    const OutputTarget t = resolve_output(path);
    m_through = t.kind == OutputKind::write_through;
    m_path = m_through ? t.requested : t.path;
    m_fd = t.fd;
    const std::string base = m_through ? spool_base() : m_path;
    remove_stale_temporaries(base);
    m_tmp = temporary_path_for(base);
    m_slot = register_temporary(m_tmp);
}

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
        if (m_through) {
            copy_spool_through();
            std::remove(m_tmp.c_str());
            return;
        }
        if (std::rename(m_tmp.c_str(), m_path.c_str()) != 0)
            throw std::runtime_error("cannot move output into place at '" + m_path + "': " + std::strerror(errno));
    } catch (...) {
        std::remove(m_tmp.c_str());
        throw;
    }
}

void AtomicOutput::copy_spool_through() {
    OutputTarget t;
    t.requested = t.path = m_path;
    t.fd = m_fd;
    const int in = ::open(m_tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (in < 0) throw std::runtime_error("cannot reopen '" + m_tmp + "': " + std::strerror(errno));
    bool owned = false;
    int out = -1;
    try {
        out = open_through(t, owned);
    } catch (...) {
        ::close(in);
        throw;
    }
    std::string buf(1 << 20, '\0');
    bool ok = true;
    int err = 0;
    for (;;) {
        const ssize_t k = ::read(in, &buf[0], buf.size());
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) { ok = false; err = errno; break; }
        if (k == 0) break;
        if (!write_all(out, buf.data(), size_t(k))) { ok = false; err = errno; break; }
    }
    ::close(in);
    if (owned) ::close(out);
    if (!ok) throw std::runtime_error("cannot write '" + m_path + "': " + std::strerror(err));
}

void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
    AtomicOutput out(path);
    write(out.temp_path());  // on a throw, ~AtomicOutput removes the temporary
    out.commit();
}

void write_file_atomically(const std::string& path, const std::string& content) {
    const OutputTarget t = resolve_output(path);
    if (t.kind == OutputKind::write_through) {  // streamed straight in: no spool needed
        write_through(t, content.data(), content.size());
        return;
    }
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
