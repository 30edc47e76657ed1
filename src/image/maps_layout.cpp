#include "image/maps_layout.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "image/color_tags.h"
#include "image/exr_layers.h"

namespace skinspace {

namespace {

// The file a channel goes to, and its channel name there.
std::pair<std::string, std::string> target_of(const std::string& channel) {
    const auto dot = channel.find('.');
    if (dot == std::string::npos) return {"", ""};  // the default R, G, B: the albedo file has it
    const std::string layer = channel.substr(0, dot), name = channel.substr(dot + 1);
    if (layer == "albedo") return {"albedo", name};
    if (layer == "params" || layer == "fit") return {name, "Y"};
    return {layer + "_" + name, "Y"};
}

}  // namespace

std::vector<std::string> split_maps_per_layer(const std::string& maps_path, const std::string& dir,
                                              const std::string& compression) {
    std::filesystem::create_directories(dir);
    std::map<std::string, std::vector<std::pair<std::string, std::string>>> files;  // file -> (source, target)
    {
        LayeredExrReader in(maps_path);
        for (const std::string& c : in.channel_names()) {
            const auto [file, name] = target_of(c);
            if (!file.empty()) files[file].push_back({c, name});
        }
    }
    const ColorTag tag = read_color_tag(maps_path);
    std::vector<std::string> written;
    for (const auto& [file, channels] : files) {
        LayeredExrReader in(maps_path);
        ExrWriteOptions opt;
        opt.compression = compression;
        opt.display_window = in.display_window();
        for (const auto& [k, v] : in.string_attributes())
            if (k == "colorSpace") opt.color_space = v;
            else opt.attributes[k] = v;
        if (tag.chromaticities) opt.chromaticities.assign(tag.chromaticities->begin(), tag.chromaticities->end());
        std::vector<ExrChannelSpec> specs;
        std::vector<std::string> names;
        for (const auto& [src, dst] : channels) {
            specs.push_back({dst, in.channel_is_half(src)});
            names.push_back(src);
        }
        const std::string out = (std::filesystem::path(dir) / (file + ".exr")).string();
        LayeredExrWriter writer(out, in.data_window(), specs, opt);
        const int strip = 64, width = in.width();
        std::vector<std::vector<float>> planes(names.size(), std::vector<float>(size_t(strip) * size_t(width)));
        std::vector<float*> ptr;
        std::vector<const float*> cptr;
        for (auto& p : planes) {
            ptr.push_back(p.data());
            cptr.push_back(p.data());
        }
        for (int row0 = 0; row0 < in.height(); row0 += strip) {
            const int rows = std::min(strip, in.height() - row0);
            in.read_rows(row0, rows, names, ptr);
            writer.write_rows(rows, cptr);
        }
        writer.commit();
        written.push_back(out);
    }
    return written;
}

}  // namespace skinspace
