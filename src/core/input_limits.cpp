#include "core/input_limits.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace skinspace {
namespace {

constexpr uint64_t kMiB = 1ull << 20;

struct Limit {
    const char* name;
    const char* variable;
    uint64_t default_mib;
};

const Limit& limit_of(InputKind kind) {
    static const Limit limits[] = {
        {"CSV", "SKINSPACE_MAX_CSV_MB", 1024},         {"TOML", "SKINSPACE_MAX_TOML_MB", 16},
        {"table", "SKINSPACE_MAX_TABLE_MB", 16384},    {"cache", "SKINSPACE_MAX_CACHE_MB", 8192},
        {"weights", "SKINSPACE_MAX_WEIGHTS_MB", 512},  {"image", "SKINSPACE_MAX_IMAGE_MB", 65536},
    };
    return limits[int(kind)];
}

// A positive number (MiB, fractions allowed so tests can set a small bound) from the
// environment, else `fallback`. A malformed value is an error rather than silently ignored:
// the user set it to change a bound.
double env_number(const char* variable, double fallback) {
    const char* v = std::getenv(variable);
    if (!v || !*v) return fallback;
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (end == v || *end != '\0' || !(x > 0) || x > 1e12)
        throw std::runtime_error(std::string("$") + variable + " = '" + v +
                                 "' is not a positive number of MiB (or Mpx); unset it or give e.g. 4096");
    return x;
}

std::string mib(uint64_t bytes) {
    return bytes < kMiB ? std::to_string(bytes) + " bytes" : std::to_string((bytes + kMiB - 1) / kMiB) + " MiB";
}

[[noreturn]] void too_large(const std::string& path, InputKind kind, const std::string& size) {
    throw std::runtime_error(path + ": " + std::string(input_kind_name(kind)) + " input " + size +
                             " is over the limit of " + mib(input_limit_bytes(kind)) + "; raise it with $" +
                             input_limit_variable(kind) + " (MiB) if the file is right");
}

// Reads from fd until EOF, at most `bound` bytes (one more is the error); for text, a NUL byte
// is an error at once (so /dev/zero costs one chunk, not the whole bound).
std::string read_bounded(int fd, const std::string& path, InputKind kind, bool text, uint64_t size_hint) {
    const uint64_t bound = input_limit_bytes(kind);
    std::string out;
    if (size_hint > 0 && size_hint <= bound) out.reserve(size_t(size_hint));
    constexpr size_t kChunk = 1 << 16;
    char buf[kChunk];
    for (;;) {
        const ssize_t k = ::read(fd, buf, kChunk);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
        if (k == 0) break;
        if (text) {
            if (const void* nul = std::memchr(buf, '\0', size_t(k)))
                throw std::runtime_error(path + ": not a text file (a NUL byte at offset " +
                                         std::to_string(out.size() + size_t(static_cast<const char*>(nul) - buf)) +
                                         "); give a " + input_kind_name(kind) + " text file");
        }
        if (out.size() + size_t(k) > bound) too_large(path, kind, "of more than " + mib(bound));
        out.append(buf, size_t(k));
    }
    return out;
}

std::string read_input(const std::string& path, InputKind kind, bool text) {
    if (path == "-") return read_bounded(0, "<stdin>", kind, text, 0);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw std::runtime_error(path + ": cannot open " + input_kind_name(kind) + " file: " + std::strerror(errno) +
                                 " (does it exist and is it readable?)");
    if (S_ISDIR(st.st_mode))
        throw std::runtime_error(path + ": is a directory; give a " + std::string(input_kind_name(kind)) + " file");
    if (S_ISREG(st.st_mode) && uint64_t(st.st_size) > input_limit_bytes(kind))
        too_large(path, kind, "of " + mib(uint64_t(st.st_size)));
    if (!S_ISREG(st.st_mode) && !text)
        throw std::runtime_error(path + ": is not a regular file (a device, FIFO or socket); a " +
                                 std::string(input_kind_name(kind)) + " file must be a regular file");
    // O_NONBLOCK: opening a FIFO with no writer returns at once (reads then see end of file)
    // instead of blocking forever; cleared right after so a connected writer is waited for.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (S_ISFIFO(st.st_mode) ? O_NONBLOCK : 0));
    if (fd < 0)
        throw std::runtime_error(path + ": cannot open " + input_kind_name(kind) + " file: " + std::strerror(errno) +
                                 " (is it readable?)");
    if (S_ISFIFO(st.st_mode)) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    try {
        std::string s = read_bounded(fd, path, kind, text, S_ISREG(st.st_mode) ? uint64_t(st.st_size) : 0);
        ::close(fd);
        if (s.empty() && S_ISFIFO(st.st_mode))
            throw std::runtime_error(path + ": the FIFO gave no data (no writer was connected); start the writer "
                                            "before skinspace, or give a file");
        return s;
    } catch (...) {
        ::close(fd);
        throw;
    }
}

}  // namespace

const char* input_kind_name(InputKind kind) { return limit_of(kind).name; }
const char* input_limit_variable(InputKind kind) { return limit_of(kind).variable; }

uint64_t input_limit_bytes(InputKind kind) {
    const Limit& l = limit_of(kind);
    return uint64_t(env_number(l.variable, double(l.default_mib)) * double(kMiB));
}

void check_input_file(const std::string& path, InputKind kind) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw std::runtime_error(path + ": cannot open " + std::string(input_kind_name(kind)) + " file: " +
                                 std::strerror(errno) + " (does it exist and is it readable?)");
    if (S_ISDIR(st.st_mode))
        throw std::runtime_error(path + ": is a directory; give a " + std::string(input_kind_name(kind)) + " file");
    if (!S_ISREG(st.st_mode))
        throw std::runtime_error(path + ": is not a regular file (a device, FIFO or socket); a " +
                                 std::string(input_kind_name(kind)) + " file must be a regular file");
    if (uint64_t(st.st_size) > input_limit_bytes(kind)) too_large(path, kind, "of " + mib(uint64_t(st.st_size)));
}

std::string read_input_text(const std::string& path, InputKind kind) { return read_input(path, kind, true); }

std::string read_input_binary(const std::string& path, InputKind kind) {
    check_input_file(path, kind);
    return read_input(path, kind, false);
}

void check_image_dimensions(const std::string& path, long long width, long long height) {
    if (width <= 0 || height <= 0)
        throw std::runtime_error("image '" + path + "' declares " + std::to_string(width) + " x " +
                                 std::to_string(height) + " pixels (damaged header?)");
    const double max_mpx = env_number("SKINSPACE_MAX_IMAGE_MPIXELS", 1024);
    const double mpx = double(width) * double(height) / 1e6;
    if (mpx > max_mpx)
        throw std::runtime_error("image '" + path + "' declares " + std::to_string(width) + " x " +
                                 std::to_string(height) + " pixels (" + std::to_string(int64_t(mpx)) +
                                 " Mpx), over the limit of " + std::to_string(int64_t(max_mpx)) +
                                 " Mpx; a damaged header, or raise $SKINSPACE_MAX_IMAGE_MPIXELS if the image is right");
}

}  // namespace skinspace
