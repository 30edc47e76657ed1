// libFuzzer target: the image-input path of `skinspace invert IMAGE` (image/rgb_reader.h:
// open_rgb_image, read every row; read_mask_image) on arbitrary bytes. The first byte picks the
// file extension the bytes are saved under (EXR is recognised by its magic number; the other
// formats go through OpenImageIO, which chooses its reader by extension first), the rest are
// the file. Refusing a file with a std::exception is the expected outcome; a crash, sanitizer
// report, hang or runaway allocation is a bug. Seeds: tests/fuzz/image_input/seeds (tiny EXR,
// PNG, JPEG and TIFF files, prefixed with their extension byte).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_support.h"
#include "image/rgb_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    static const char* const kExt[] = {"exr", "png", "jpg", "tif"};
    static const std::string base = skinspace::fuzz::scratch_path("image");
    const std::string path = base + "." + kExt[data[0] % 4];
    skinspace::fuzz::write_file(path, data + 1, size - 1);
    try {
        auto reader = skinspace::open_rgb_image(path);
        // Bound the work a header can ask for (the CLI streams any size; the fuzzer must not
        // spend its time on one 65536^2 image).
        const long pixels = long(reader->width()) * long(reader->height());
        if (pixels > 0 && pixels <= (1 << 20)) {
            std::vector<float> rgb(3 * size_t(reader->width()) * 16);
            for (int y = 0; y < reader->height(); y += 16) {
                const int rows = std::min(16, reader->height() - y);
                reader->read_rows(y, rows, rgb.data());
            }
            (void)skinspace::read_mask_image(path, reader->width(), reader->height());
        }
    } catch (const std::exception&) {
    }
    std::remove(path.c_str());
    return 0;
}
