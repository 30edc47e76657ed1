#pragma once
// Atomic output: write to "<path>.tmp.<pid>.<n>" in the same directory, fsync, rename over
// `path`. An exception leaves either the old file or none, never a half-written one; so does
// SIGINT / SIGTERM / SIGHUP (Ctrl-C, kill): a handler, installed on first use where the signal
// still has its default action, removes the temporaries in flight and re-raises. (SIGKILL
// cannot be caught: it may leave a "*.tmp.*" file, but never a partial `path`.)
// Throws std::runtime_error naming the path and the OS reason (permission, full disk, ...).
#include <functional>
#include <string>

namespace skinspace {

// Calls write(tmp_path) to produce the file, then renames. If write throws, the temporary is
// removed and the exception propagates.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

// The temporary name write_atomically uses for `path` (unique per process and call).
std::string temporary_path_for(const std::string& path);

// The same contract for writers that stream into a file over a long time (EXR strips):
// temp_path() is registered for removal on Ctrl-C / SIGTERM from construction; commit()
// fsyncs and renames it over the final path; destruction without commit removes it.
// Not thread-safe (one owner).
class AtomicOutput {
public:
    explicit AtomicOutput(std::string path);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;
    const std::string& path() const { return m_path; }
    const std::string& temp_path() const { return m_tmp; }
    void commit();  // throws std::runtime_error naming the path (fsync or rename failed)

private:
    std::string m_path, m_tmp;
    int m_slot = -1;
    bool m_done = false;
};

// Convenience for text/binary content already in memory.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace skinspace
