#include "image/image_integrity.h"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace skinspace {
namespace {

constexpr long kTail = 4096;

struct File {
    FILE* f;
    ~File() {
        if (f) std::fclose(f);
    }
};

}  // namespace

void check_image_integrity(const std::string& path, const std::string& format, long long width, long long height,
                           int channels, size_t bytes_per_channel, const std::string& compression) {
    if (format != "png" && format != "jpeg" && format != "tiff") return;
    File file{std::fopen(path.c_str(), "rb")};
    if (!file.f) throw std::runtime_error("cannot read image '" + path + "'");
    std::fseek(file.f, 0, SEEK_END);
    const long size = std::ftell(file.f);
    const long from = size > kTail ? size - kTail : 0;
    std::string head(2, '\0'), tail(size_t(size - from), '\0');
    std::fseek(file.f, 0, SEEK_SET);
    const bool head_ok = std::fread(&head[0], 1, 2, file.f) == 2;
    std::fseek(file.f, from, SEEK_SET);
    const bool tail_ok = std::fread(&tail[0], 1, tail.size(), file.f) == tail.size();
    auto damaged = [&](const std::string& why) {
        throw std::runtime_error("image '" + path + "' is damaged: " + why + "; re-export or restore the file");
    };
    if (!head_ok || !tail_ok) damaged("it cannot be read to its end");
    const double decoded = double(width) * double(height) * double(channels) * double(bytes_per_channel);
    if (format == "tiff") {
        // Found by the image_input fuzz target: a 231-byte TIFF declaring 6 x 63236 pixels made
        // libtiff fail strip after strip (27 s under ASan) instead of once.
        // Uncompressed: at most 8 decoded bytes per file byte (a 1-bit mask decodes to 8-bit).
        const bool raw = compression == "none";
        if (decoded > (raw ? 8.0 * double(size) + 4096.0 : 5000.0 * double(size)))
            damaged("its header declares " + std::to_string(width) + " x " + std::to_string(height) + " pixels (" +
                    std::to_string((long long)decoded) + " bytes decoded), more than a " + std::to_string(size) +
                    "-byte " + (raw ? "uncompressed" : "compressed") + " TIFF can hold");
        return;
    }
    if (format == "png") {
        if (tail.find("IEND") == std::string::npos) damaged("truncated PNG (no IEND chunk at its end)");
        if (decoded > 1100.0 * double(size))
            damaged("its header declares " + std::to_string(width) + " x " + std::to_string(height) + " pixels (" +
                    std::to_string((long long)(decoded / 1e6)) + " MB decoded), more than a " + std::to_string(size) +
                    "-byte PNG can hold");
    } else {
        if (head != "\xFF\xD8") damaged("not a JPEG (no start-of-image marker)");
        if (tail.find("\xFF\xD9") == std::string::npos) damaged("truncated JPEG (no end-of-image marker)");
    }
}

}  // namespace skinspace
