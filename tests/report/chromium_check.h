#pragma once
// Loads a generated report page in headless Chromium and counts the <img> elements that
// decoded (complete and naturalWidth > 0). The page is copied with a small script appended
// that writes "IMG-CHECK <decoded> <total>" into the DOM on `load`; `chromium --dump-dom`
// prints the DOM after the load event. Headless as root needs --no-sandbox.
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace skinspace::testing {

// "chromium" when it is on PATH (Debian package chromium), else "".
inline std::string find_chromium() {
    for (const char* name : {"chromium", "chromium-browser"}) {
        const std::string cmd = std::string("command -v ") + name + " > /dev/null 2>&1";
        if (std::system(cmd.c_str()) == 0) return name;
    }
    return "";
}

struct ImageCheck {
    int decoded = -1, total = -1;
    std::string dom_tail;  // for failure messages
};

// One headless Chromium per page, all started at once (each is mostly start-up latency).
inline std::vector<ImageCheck> check_images_in_chromium(const std::string& chromium,
                                                        const std::vector<std::string>& html_paths,
                                                        const std::string& scratch_dir) {
    const std::string probe =
        "<script>window.addEventListener('load',function(){var im=document.images,ok=0;"
        "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;}"
        "var p=document.createElement('pre');p.textContent='IMG-CHECK '+ok+' '+im.length;"
        "document.body.appendChild(p);});</script>";
    std::string cmd;
    for (size_t k = 0; k < html_paths.size(); ++k) {
        std::ifstream in(html_paths[k], std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        std::string page = ss.str();
        const size_t at = page.rfind("</body>");
        page.insert(at == std::string::npos ? page.size() : at, probe);
        const std::string base = scratch_dir + "/chromium_check_" + std::to_string(k);
        std::ofstream(base + ".html", std::ios::binary) << page;
        cmd += "timeout 120 " + chromium + " --headless --no-sandbox --disable-gpu --virtual-time-budget=10000 "
               "--user-data-dir='" + base + ".profile' --dump-dom 'file://" + base + ".html' > '" + base +
               ".dom' 2> '" + base + ".err' & ";
    }
    cmd += "wait";
    (void)std::system(cmd.c_str());
    std::vector<ImageCheck> out;
    for (size_t k = 0; k < html_paths.size(); ++k) {
        std::ifstream d(scratch_dir + "/chromium_check_" + std::to_string(k) + ".dom");
        std::stringstream ds;
        ds << d.rdbuf();
        const std::string text = ds.str();
        ImageCheck r;
        std::smatch m;
        if (std::regex_search(text, m, std::regex("IMG-CHECK (\\d+) (\\d+)"))) {
            r.decoded = std::stoi(m[1]);
            r.total = std::stoi(m[2]);
        }
        r.dom_tail = text.size() > 300 ? text.substr(text.size() - 300) : text;
        out.push_back(r);
    }
    return out;
}

}  // namespace skinspace::testing
