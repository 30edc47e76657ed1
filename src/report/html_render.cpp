#include "report/html_render.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.h"
#include "core/paths.h"

namespace skinspace {
namespace {

// Runs argv (PATH lookup for argv[0]); returns the exit status, -1 when it could not start.
int run_process(const std::vector<std::string>& argv, bool quiet) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        if (quiet) {
            const int fd = open("/dev/null", O_WRONLY);
            if (fd >= 0) {
                dup2(fd, 1);
                dup2(fd, 2);
            }
        } else {
            dup2(2, 1);  // the renderer's chatter goes to stderr with ours
        }
        execvp(args[0], args.data());
        _exit(127);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool has_matplotlib(const std::string& python) {
    // find_spec instead of import: a full matplotlib import costs ~1 s, paid again by the renderer.
    return run_process({python, "-c",
                        "import importlib.util, sys; "
                        "sys.exit(not all(importlib.util.find_spec(m) for m in ('matplotlib', 'numpy')))"},
                       true) == 0;
}

}  // namespace

std::string report_json_path(const std::string& html_path) {
    std::filesystem::path p(html_path);
    if (p.extension() == ".html" || p.extension() == ".htm") return p.replace_extension(".json").string();
    return html_path + ".json";
}

std::string find_plot_python() {
    std::vector<std::string> tried;
    if (const char* env = std::getenv("SKINSPACE_PYTHON"); env && *env) {
        if (has_matplotlib(env)) return env;
        tried.push_back(env);
    } else {
        for (const char* c : {"python3", "/usr/bin/python3"}) {
            if (has_matplotlib(c)) return c;
            tried.push_back(c);
        }
    }
    std::string list;
    for (const std::string& t : tried) list += (list.empty() ? "" : ", ") + t;
    throw std::runtime_error("the report figures need Python 3 with matplotlib and numpy, and none was found (tried: " +
                             list + "); install the Debian packages: apt-get install python3-matplotlib "
                             "python3-numpy (or set SKINSPACE_PYTHON to a python3 that has them)");
}

std::string report_renderer_path() { return root_dir() + "/tools/report/render_report.py"; }

void render_report_html(const std::string& python, const std::string& json_path, const std::string& html_path) {
    const std::string script = report_renderer_path();
    if (!std::filesystem::exists(script))
        throw std::runtime_error("report renderer " + script +
                                 " not found; set SKINSPACE_ROOT to the folder holding config/, lut/ and tools/report/ (a source checkout or <prefix>/share/skinspace)");
    write_atomically(html_path, [&](const std::string& tmp) {
        const int rc = run_process({python, script, json_path, tmp}, false);
        if (rc != 0)
            throw std::runtime_error("report renderer " + script + " failed (exit status " + std::to_string(rc) +
                                     ") on " + json_path + "; its message is above");
    });
}

}  // namespace skinspace
