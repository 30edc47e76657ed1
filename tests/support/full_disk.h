#pragma once
// Running code as if the disk were full, for the fault tests. Two ways, neither needing
// special hardware:
//  * in_child_with_file_limit: a forked child under RLIMIT_FSIZE (any user, so it runs in
//    every CI): a write past the limit fails with EFBIG ("File too large"), as a full disk
//    fails with ENOSPC. SIGXFSZ is ignored so the write returns the error instead of
//    killing the child. The limit and the ignored signal survive exec, so a child can also
//    run the skinspace binary.
//  * TinyTmpfs: a real full file system (ENOSPC), a tmpfs of a few pages; mounting needs
//    root (CAP_SYS_ADMIN), so callers skip where ok() is false.
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace skinspace::testing {

struct ChildOutcome {
    bool threw = false;   // the callable threw std::exception
    std::string message;  // its what()
    int exit_code = -1;   // from exec'd programs (run_child: their exit status)
};

// Runs `body` in a forked child with file sizes limited to `limit_bytes`. `body` returns an
// exit code (used by exec-style bodies) or throws; the outcome comes back through a pipe.
inline ChildOutcome in_child_with_file_limit(rlim_t limit_bytes, const std::function<int()>& body) {
    int fds[2];
    if (::pipe(fds) != 0) return {};
    pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
        std::signal(SIGXFSZ, SIG_IGN);
        rlimit lim{limit_bytes, limit_bytes};
        ::setrlimit(RLIMIT_FSIZE, &lim);
        char tag = 'R';
        std::string msg;
        int code = 0;
        try {
            code = body();
        } catch (const std::exception& e) {
            tag = 'T';
            msg = e.what();
        }
        ssize_t ignored = ::write(fds[1], &tag, 1);
        ignored = ::write(fds[1], msg.data(), msg.size());
        (void)ignored;
        ::_exit(code);
    }
    ::close(fds[1]);
    std::string got;
    char buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, size_t(n));
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ChildOutcome out;
    out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    out.threw = !got.empty() && got[0] == 'T';
    out.message = got.empty() ? "" : got.substr(1);
    return out;
}

class TinyTmpfs {
public:
    // A tmpfs of `bytes` (rounded up to pages) mounted at `dir` (created).
    TinyTmpfs(const std::filesystem::path& dir, size_t bytes) : m_dir(dir) {
        std::filesystem::create_directories(dir);
        std::string opts = "size=" + std::to_string(bytes);
        m_ok = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts.c_str()) == 0;
    }
    ~TinyTmpfs() {
        if (m_ok) ::umount(m_dir.c_str());
    }
    TinyTmpfs(const TinyTmpfs&) = delete;
    TinyTmpfs& operator=(const TinyTmpfs&) = delete;
    bool ok() const { return m_ok; }

private:
    std::filesystem::path m_dir;
    bool m_ok = false;
};

// Files in `dir` whose name contains ".tmp." (atomic_file.h's temporaries).
inline int temporaries_in(const std::filesystem::path& dir) {
    int n = 0;
    std::error_code ec;
    for (auto& e : std::filesystem::directory_iterator(dir, ec))
        n += e.path().filename().string().find(".tmp.") != std::string::npos;
    return n;
}

}  // namespace skinspace::testing
