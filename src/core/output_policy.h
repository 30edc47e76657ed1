#pragma once
// Where an output's bytes go, decided once for every command (core/atomic_file.h applies it):
//  - a regular file or a new path: written atomically (temporary in the same directory, fsync,
//    rename over it), as before;
//  - a symlink: resolved (through every link) and its target written atomically; the link
//    itself is kept;
//  - a device, a FIFO, a socket, anything under /dev or /proc, or "-" (stdout): written through,
//    streamed into the node as it is; nothing is ever renamed over it (so `-o /dev/null` or
//    `-o /dev/stdout` never replace the node);
//  - a directory: refused.
// Commands also call refuse_output_over_inputs() before any work, so that `-o` naming one of
// the inputs (same device and inode, through links) is an error instead of a destroyed input.
// Thread-safety: free functions without shared state.
#include <string>
#include <vector>

namespace skinspace {

enum class OutputKind {
    replace_atomically,  // temporary next to `path`, renamed over it
    write_through,       // streamed into `path` (or into file descriptor `fd`)
};

struct OutputTarget {
    std::string requested;  // as the user gave it
    std::string path;       // resolved: symlinks followed (for replace_atomically)
    OutputKind kind = OutputKind::replace_atomically;
    int fd = -1;            // >= 0: write through this already open descriptor ("-" = 1,
                            // /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N)
};

// Decides the policy for `requested`. Throws std::runtime_error for an empty path, a directory,
// or a symlink loop, naming the path and what to do.
OutputTarget resolve_output(const std::string& requested);

// Throws std::runtime_error "output 'O' is the same file as input 'I' ..." when an existing
// regular file named by `outputs` is the same file (st_dev, st_ino, through links) as one of
// `inputs`. Empty names, "-" and paths that do not exist are skipped.
void refuse_output_over_inputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

// For commands with long work before their only write (bake, build-cache, train-mlp): throws
// std::runtime_error, naming the path, when `requested` is a directory or the folder its bytes
// would go to (through symlinks) does not exist, so that the failure comes before the work.
void check_output_folder(const std::string& requested);

// Removes "<name>.tmp.<pid>.<n>" siblings of `path` (the temporaries of core/atomic_file.h)
// whose process no longer exists (a run killed by SIGKILL or a power cut). Temporaries of
// live processes, and any other file, are left alone. Returns how many were removed. (A pid is
// only meaningful on this host: on a file system shared between hosts, one path must have one
// writer at a time, as bake's output lock ensures for tables.)
int remove_stale_temporaries(const std::string& path);

}  // namespace skinspace
