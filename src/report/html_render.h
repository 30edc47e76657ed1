#pragma once
// Turning a report's JSON into the self-contained HTML page: the figures are drawn by
// tools/report/render_report.py with matplotlib (Debian python3-matplotlib), which reads only
// the JSON (every number is computed in C++), embeds each figure as a base64 PNG and writes one
// HTML file that opens offline.
//
// Python: $SKINSPACE_PYTHON when set (and only that), else the first of `python3` on PATH and
// /usr/bin/python3 that can `import matplotlib` (a pyenv or venv python3 first on PATH may lack
// Debian's dist-packages, hence the fallback).
// Throws std::runtime_error: no usable python (names the package to install and what was
// tried); the script missing (names its path); the script failing (its exit status; its own
// message went to stderr). The HTML is written atomically (core/atomic_file.h).
// Thread-safety: runs a child process; no shared state.
#include <string>

namespace skinspace {

// "dir/report.html" -> "dir/report.json" (a name without ".html" gets ".json" appended).
std::string report_json_path(const std::string& html_path);

// A python3 that imports matplotlib (see above); throws when there is none.
std::string find_plot_python();

// root_dir()/tools/report/render_report.py
std::string report_renderer_path();

// Runs the renderer: json_path -> html_path (atomically).
void render_report_html(const std::string& python, const std::string& json_path, const std::string& html_path);

}  // namespace skinspace
