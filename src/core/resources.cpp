#include "core/resources.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <stdexcept>
#include <sys/file.h>
#include <unistd.h>

namespace skinspace {
namespace {

uint64_t read_number(const char* path) {
    std::ifstream f(path);
    std::string s;
    if (!(f >> s) || s == "max") return 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    return end && *end == '\0' ? v : 0;
}

std::string gib(uint64_t b) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f GiB", double(b) / double(1ull << 30));
    return buf;
}

// One "Key: N kB" line of /proc/meminfo in bytes; 0 when absent.
uint64_t meminfo_bytes(const std::string& wanted) {
    std::ifstream meminfo("/proc/meminfo");
    for (std::string key; meminfo >> key;) {
        unsigned long long kib = 0;
        meminfo >> kib;
        if (key == wanted) return uint64_t(kib) * 1024;
        meminfo.ignore(1 << 10, '\n');
    }
    return 0;
}

}  // namespace

uint64_t machine_memory_bytes() {
    uint64_t total = meminfo_bytes("MemTotal:");
    // A container's limit is what the kernel enforces (v2, then v1; "max" or huge = none).
    for (const char* p : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
        const uint64_t limit = read_number(p);
        if (limit > 0 && (total == 0 || limit < total)) total = limit;
    }
    return total;
}

uint64_t available_memory_bytes() {
    uint64_t avail = meminfo_bytes("MemAvailable:");
    // In a container: what is left under its limit (v2, then v1), when smaller.
    const char* pairs[2][2] = {{"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"},
                               {"/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes"}};
    for (const auto& p : pairs) {
        const uint64_t limit = read_number(p[0]), used = read_number(p[1]);
        if (limit == 0 || used == 0) continue;
        const uint64_t left = limit > used ? limit - used : 0;
        if (avail == 0 || left < avail) avail = left;
        break;
    }
    return avail;
}

void check_memory_budget(uint64_t need_bytes, const std::string& what, const std::string& how_to_reduce, bool force) {
    const uint64_t have = machine_memory_bytes();
    if (force || have == 0 || need_bytes <= have) return;
    throw std::runtime_error(what + " needs about " + gib(need_bytes) + " of memory, this machine has " + gib(have) +
                             "; " + how_to_reduce + " (or --force to try anyway)");
}

OutputLock::OutputLock(const std::string& path) : m_lock(path + ".lock") {
    m_fd = ::open(m_lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (m_fd < 0)
        throw std::runtime_error("cannot create the lock file '" + m_lock + "': " + std::strerror(errno) +
                                 " (is the output folder writable?)");
    if (::flock(m_fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        char pid[32] = {0};
        const ssize_t n = ::pread(m_fd, pid, sizeof pid - 1, 0);
        ::close(m_fd);
        m_fd = -1;
        if (err == EWOULDBLOCK)
            throw std::runtime_error("another run is writing '" + path + "' (lock '" + m_lock + "' held" +
                                     (n > 0 ? " by pid " + std::string(pid, size_t(n)) : std::string()) +
                                     "); wait for it to finish or choose another -o");
        throw std::runtime_error("cannot lock '" + m_lock + "': " + std::strerror(err));
    }
    const std::string me = std::to_string(::getpid());
    if (::ftruncate(m_fd, 0) == 0 && ::pwrite(m_fd, me.data(), me.size(), 0) < 0) {
        // The pid is only for the message of a second run; the lock itself holds without it.
    }
}

OutputLock::~OutputLock() {
    if (m_fd < 0) return;
    ::unlink(m_lock.c_str());  // while still locked: no other run can hold this inode yet
    ::close(m_fd);
}

}  // namespace skinspace
