#include "core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <unistd.h>

namespace skinspace {

void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
    std::string tmp = path + ".tmp." + std::to_string(::getpid());
    try {
        write(tmp);
        int fd = ::open(tmp.c_str(), O_RDONLY);
        if (fd < 0)
            throw std::runtime_error("cannot reopen temporary output '" + tmp +
                                     "': " + std::strerror(errno));
        bool ok = ::fsync(fd) == 0;
        int err = errno;
        ::close(fd);
        if (!ok) throw std::runtime_error("cannot flush '" + tmp + "': " + std::strerror(err));
        if (std::rename(tmp.c_str(), path.c_str()) != 0)
            throw std::runtime_error("cannot move output into place at '" + path +
                                     "': " + std::strerror(errno));
    } catch (...) {
        std::remove(tmp.c_str());
        throw;
    }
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
