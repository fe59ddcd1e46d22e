#include "core/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/limits.h"

namespace tetrast {

namespace OIIO = OIIO_NAMESPACE;

Image::Image(int width, int height, Rgba fill) : width_(width), height_(height) {
    TETRAST_CHECK(width >= 0 && height >= 0);
    data_.resize(pixelCount() * 4);
    for (size_t i = 0; i < pixelCount(); ++i)
        std::copy(fill.begin(), fill.end(), data_.begin() + static_cast<ptrdiff_t>(i * 4));
}

Rgba Image::at(int x, int y) const {
    const float* p = pixel(x, y);
    return {p[0], p[1], p[2], p[3]};
}

void Image::set(int x, int y, const Rgba& v) { std::copy(v.begin(), v.end(), pixel(x, y)); }

uint8_t floatToUnorm8(float c) {
    if (!(c > 0.f)) return 0;  // also NaN → 0
    if (c >= 1.f) return 255;
    return static_cast<uint8_t>(std::floor(static_cast<double>(c) * 255.0 + 0.5));
}

static uint16_t floatToUnorm16(float c) {
    if (!(c > 0.f)) return 0;
    if (c >= 1.f) return 65535;
    return static_cast<uint16_t>(std::floor(static_cast<double>(c) * 65535.0 + 0.5));
}

void writeImage(const std::filesystem::path& path, const Image& img, const ImageWriteOptions& opt) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out)
        throw InputError(FileLoc{path.string()}, "cannot write image: no writer for extension '" +
                                                     ext + "' (" + OIIO::geterror() + ")");
    const int w = img.width(), h = img.height();
    bool ok = false;
    if (ext == ".png" || ext == ".ppm" || ext == ".tga" || ext == ".bmp") {
        const bool sixteen = opt.png16 && ext == ".png";
        OIIO::ImageSpec spec(w, h, 4, sixteen ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8);
        // Our values are the framebuffer values: tell OIIO not to un-premultiply.
        spec.attribute("oiio:UnassociatedAlpha", 1);
        spec.attribute("oiio:ColorSpace", "Linear");
        if (!out->open(path.string(), spec))
            throw InputError(FileLoc{path.string()}, "cannot open for writing: " + out->geterror());
        if (sixteen) {
            std::vector<uint16_t> buf(img.pixelCount() * 4);
            for (size_t i = 0; i < buf.size(); ++i) buf[i] = floatToUnorm16(img.data()[i]);
            ok = out->write_image(OIIO::TypeDesc::UINT16, buf.data());
        } else {
            std::vector<uint8_t> buf(img.pixelCount() * 4);
            for (size_t i = 0; i < buf.size(); ++i) buf[i] = floatToUnorm8(img.data()[i]);
            ok = out->write_image(OIIO::TypeDesc::UINT8, buf.data());
        }
    } else {
        OIIO::ImageSpec spec(w, h, 4, opt.exrHalf ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
        spec.attribute("oiio:ColorSpace", "Linear");
        if (!out->open(path.string(), spec))
            throw InputError(FileLoc{path.string()}, "cannot open for writing: " + out->geterror());
        ok = out->write_image(OIIO::TypeDesc::FLOAT, img.data().data());
    }
    if (!ok) throw InputError(FileLoc{path.string()}, "write failed: " + out->geterror());
    if (!out->close()) throw InputError(FileLoc{path.string()}, "close failed: " + out->geterror());
}

Image readImage(const std::filesystem::path& path) {
    requireInputFile(path, "an image file");
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // keep stored values as they are
    auto in = OIIO::ImageInput::open(path.string(), &config);
    if (!in) throw InputError(FileLoc{path.string()}, "cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    const int w = spec.width, h = spec.height, nc = spec.nchannels;
    if (w <= 0 || h <= 0 || nc < 1) throw InputError(FileLoc{path.string()}, "image has no pixels");
    const FileLoc at(path.string());
    std::vector<float> buf(requireMemory(
        checkedProduct({static_cast<size_t>(w), static_cast<size_t>(h), static_cast<size_t>(nc)},
                       at, "image size"),
        sizeof(float), at, "pixels"));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, buf.data()))
        throw InputError(FileLoc{path.string()}, "cannot read pixels: " + in->geterror());
    in->close();
    Image img(w, h);
    // 8- and 16-bit files: OIIO converts k → k/(2^n−1) in float, which is our decode.
    for (size_t i = 0; i < img.pixelCount(); ++i) {
        const float* s = &buf[i * static_cast<size_t>(nc)];
        float* d = &img.data()[i * 4];
        if (nc == 1) {
            d[0] = d[1] = d[2] = s[0];
            d[3] = 1.f;
        } else if (nc == 2) {
            d[0] = d[1] = d[2] = s[0];
            d[3] = s[1];
        } else if (nc == 3) {
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
            d[3] = 1.f;
        } else {
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
            d[3] = s[3];
        }
    }
    return img;
}

}  // namespace tetrast
