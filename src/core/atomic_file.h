#pragma once
// Atomic output: write to "<path>.tmp.<pid>.<n>" in the same directory, fsync, rename over
// `path`. An exception leaves either the old file or none, never a half-written one; so does
// SIGINT / SIGTERM / SIGHUP (Ctrl-C, kill): a handler, installed on first use where the signal
// still has its default action, removes the temporaries in flight and re-raises. (SIGKILL
// cannot be caught: it may leave a "*.tmp.*" file, but never a partial `path`.)
// Throws std::runtime_error naming the path and the OS reason (permission, full disk, ...).
//
// Which outputs get a rename is core/output_policy.h's decision, applied here for every writer:
// a symlink's target is replaced (the link stays); a device, FIFO, /dev or /proc node, or "-"
// (stdout) is written through: the writer fills a spool file in $TMPDIR, copied into the node
// on commit (writers such as HDF5 and OpenEXR need a seekable file), so a failed run writes
// nothing there either. Stale temporaries of dead processes next to `path` are removed first.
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
    const std::string& path() const { return m_path; }  // the resolved target
    const std::string& temp_path() const { return m_tmp; }
    void commit();  // throws std::runtime_error naming the path (fsync, rename or copy failed)

private:
    void copy_spool_through();
    std::string m_path, m_tmp;
    int m_fd = -1;           // write-through into this open descriptor (stdout, /dev/fd/N)
    bool m_through = false;  // write-through: m_tmp is a spool copied into m_path
    int m_slot = -1;
    bool m_done = false;
};

// Convenience for text/binary content already in memory.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace skinspace
