#pragma once
// Resource checks a command makes before its work, so that an impossible run fails at once
// with what to change instead of after hours (or with std::bad_alloc):
//  - machine memory (the smaller of MemTotal and the cgroup memory limit) against an estimate;
//  - an exclusive lock on an output, so two runs writing one path cannot both compute it.
// Thread-safety: free functions read /proc and /sys only; an OutputLock has one owner.
#include <cstdint>
#include <string>

namespace skinspace {

// Physical memory this process may use, bytes: min(MemTotal, cgroup v2 memory.max / v1
// limit_in_bytes). 0 when it cannot be read (then memory checks pass).
uint64_t machine_memory_bytes();

// Memory this process could still take, bytes: /proc/meminfo MemAvailable, or less under a
// cgroup limit (limit - current usage). 0 when it cannot be read. A snapshot: other processes
// change it at any time, so callers keep a margin.
uint64_t available_memory_bytes();

// Throws std::runtime_error when `need_bytes` exceeds machine_memory_bytes() (and `force` is
// false): "<what> needs about X GiB, this machine has Y GiB; <how_to_reduce> (or --force)".
void check_memory_budget(uint64_t need_bytes, const std::string& what, const std::string& how_to_reduce, bool force);

// An exclusive, non-blocking lock on "<path>.lock" (flock), released on destruction (the lock
// file is removed then). A second process asking for it throws std::runtime_error at once
// naming the path and the holder's pid. The kernel drops the lock when the holder dies, so a
// killed run never blocks the next one (its stale lock file is simply re-locked).
class OutputLock {
public:
    explicit OutputLock(const std::string& path);
    ~OutputLock();
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;
    const std::string& lock_path() const { return m_lock; }

private:
    std::string m_lock;
    int m_fd = -1;
};

}  // namespace skinspace
