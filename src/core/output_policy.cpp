#include "core/output_policy.h"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <filesystem>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace skinspace {
namespace {

namespace fs = std::filesystem;

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Descriptor named by the path itself, without opening anything: these names reopen (or alias)
// the process's own descriptors, and re-opening a redirected stdout would truncate or lose an
// append (`>> log`), so their bytes go to the descriptor that is already open.
int descriptor_named(const std::string& p) {
    if (p == "-" || p == "/dev/stdout") return 1;
    if (p == "/dev/stderr") return 2;
    for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
        if (!starts_with(p, prefix)) continue;
        const std::string n = p.substr(std::strlen(prefix));
        if (n.empty() || n.size() > 6 || n.find_first_not_of("0123456789") != std::string::npos) return -1;
        return std::atoi(n.c_str());
    }
    return -1;
}

// Follows a chain of symlinks (dangling ones included: the target is then a new path, written
// atomically). 40 links is the kernel's own limit (ELOOP).
std::string follow_links(const std::string& requested) {
    fs::path p = requested;
    for (int hops = 0; hops < 40; ++hops) {
        struct stat st {};
        if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p.string();
        std::error_code ec;
        fs::path target = fs::read_symlink(p, ec);
        if (ec) throw std::runtime_error("cannot resolve the symlink '" + p.string() + "': " + ec.message());
        p = target.is_absolute() ? target : p.parent_path() / target;
    }
    throw std::runtime_error("output '" + requested + "' is a loop of symlinks; give a plain file path with -o");
}

}  // namespace

OutputTarget resolve_output(const std::string& requested) {
    if (requested.empty()) throw std::runtime_error("empty output path; give a file name with -o (or - for stdout)");
    OutputTarget t;
    t.requested = requested;
    t.fd = descriptor_named(requested);
    if (t.fd >= 0) {
        t.kind = OutputKind::write_through;
        t.path = requested == "-" ? "<stdout>" : requested;
        return t;
    }
    t.path = follow_links(requested);
    struct stat st {};
    const bool exists = ::stat(t.path.c_str(), &st) == 0;
    if (exists && S_ISDIR(st.st_mode))
        throw std::runtime_error("output '" + requested + "' is a directory; give a file name inside it with -o");
    // Never rename anything over a node in /dev or /proc, whatever it looks like (a root user's
    // `-o /dev/full` used to turn the device into a regular file).
    const bool system_node = starts_with(t.path, "/dev/") || starts_with(t.path, "/proc/") ||
                             starts_with(requested, "/dev/") || starts_with(requested, "/proc/");
    if ((exists && !S_ISREG(st.st_mode)) || system_node) t.kind = OutputKind::write_through;
    return t;
}

void refuse_output_over_inputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
    for (const std::string& out : outputs) {
        struct stat so {};
        if (out.empty() || out == "-" || ::stat(out.c_str(), &so) != 0 || !S_ISREG(so.st_mode)) continue;
        for (const std::string& in : inputs) {
            struct stat si {};
            if (in.empty() || in == "-" || ::stat(in.c_str(), &si) != 0) continue;
            if (si.st_dev == so.st_dev && si.st_ino == so.st_ino)
                throw std::runtime_error("output '" + out + "' is the same file as input '" + in +
                                         "'; writing it would destroy the input: give another output path with -o");
        }
    }
}

void check_output_folder(const std::string& requested) {
    const OutputTarget t = resolve_output(requested);  // refuses a directory, a symlink loop
    if (t.kind != OutputKind::replace_atomically) return;
    const fs::path p = t.path;
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw std::runtime_error("output '" + requested + "': the folder '" + dir.string() +
                                 "' does not exist; create it or choose another -o");
}

int remove_stale_temporaries(const std::string& path) {
    const fs::path p = path;
    const std::string dir = p.parent_path().empty() ? std::string(".") : p.parent_path().string();
    const std::string prefix = p.filename().string() + ".tmp.";
    DIR* d = ::opendir(dir.c_str());
    if (!d) return 0;
    int removed = 0;
    while (const dirent* e = ::readdir(d)) {
        const std::string name = e->d_name;
        if (!starts_with(name, prefix.c_str())) continue;
        // "<pid>.<n>", both decimal: anything else is not ours and is left alone.
        const std::string rest = name.substr(prefix.size());
        const size_t dot = rest.find('.');
        if (dot == 0 || dot == std::string::npos || dot + 1 == rest.size() || dot > 9 ||
            rest.find_first_not_of("0123456789.") != std::string::npos || rest.find('.', dot + 1) != std::string::npos)
            continue;
        const pid_t pid = pid_t(std::atol(rest.substr(0, dot).c_str()));
        if (pid <= 0 || pid == ::getpid()) continue;
        // ESRCH: no such process. EPERM means it exists (another user's): keep its file.
        if (::kill(pid, 0) == 0 || errno != ESRCH) continue;
        const std::string victim = dir + "/" + name;
        struct stat st {};
        if (::lstat(victim.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::unlink(victim.c_str()) == 0) ++removed;
    }
    ::closedir(d);
    return removed;
}

}  // namespace skinspace
