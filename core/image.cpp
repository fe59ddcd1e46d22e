#include "core/image.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_output.h"
#include "core/imageio/image_io_module.h"
#include "core/limits.h"

namespace tetrast {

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

bool straightAlphaRepresentable(const Image& img) {
    const std::span<const float> d = img.data();
    for (size_t i = 0; i < d.size(); i += 4) {
        const float a = d[i + 3];
        for (size_t c = 0; c < 3; ++c)
            if (!(d[i + c] <= a)) return false;  // NaN is not representable either
    }
    return true;
}

Rgba unpremultiply(const Rgba& p) {
    if (!(p[3] > 0.f)) return {0.f, 0.f, 0.f, p[3]};
    return {p[0] / p[3], p[1] / p[3], p[2] / p[3], p[3]};
}

namespace {

// ---- the lazily loaded codec module -------------------------------------------------------

constexpr const char* kModuleName = "libtetrast_imageio.so";

std::string executableDir() {
    std::string buf(4096, '\0');
    const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
    if (n <= 0) return "";
    buf.resize(static_cast<size_t>(n));
    const size_t slash = buf.find_last_of('/');
    return slash == std::string::npos ? "" : buf.substr(0, slash);
}

// Candidates in order: $TETRAST_IMAGEIO, next to the executable, ../lib/tetrast beside it,
// then the plain name (the binaries' run path, LD_LIBRARY_PATH, the system's folders).
const TetrastImageIoApi* loadModule() {
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("TETRAST_IMAGEIO"); env && *env) candidates.push_back(env);
    if (const std::string dir = executableDir(); !dir.empty()) {
        candidates.push_back(dir + "/" + kModuleName);
        candidates.push_back(dir + "/../lib/tetrast/" + kModuleName);
    }
    candidates.push_back(kModuleName);
    std::string tried;
    for (const std::string& c : candidates) {
        void* h = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!h) {
            const char* why = ::dlerror();
            tried += "\n  " + c + ": " + (why ? why : "not loadable");
            continue;
        }
        auto entry = reinterpret_cast<TetrastImageIoEntry>(::dlsym(h, TETRAST_IMAGEIO_ENTRY));
        const TetrastImageIoApi* api = entry ? entry() : nullptr;
        if (api && api->abiVersion == TETRAST_IMAGEIO_ABI) return api;
        tried += "\n  " + c + ": not a tetrast image I/O module of interface version " +
                 std::to_string(TETRAST_IMAGEIO_ABI);
        ::dlclose(h);
    }
    throw Error(std::string("image I/O is not available: cannot load ") + kModuleName +
                " (set TETRAST_IMAGEIO to its path); tried:" + tried);
}

const TetrastImageIoApi& imageIo() {
    static const TetrastImageIoApi* api = loadModule();
    return *api;
}

// ---- writing ------------------------------------------------------------------------------

std::string lowerExtension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return ext;
}

// The file's channels for an 8/16-bit format: straight RGBA, opaque RGB, or the stored values.
std::vector<float> integerFileChannels(const Image& img, AlphaStorage alpha, int& nch) {
    const std::span<const float> d = img.data();
    std::vector<float> v;
    if (alpha == AlphaStorage::Stored) {
        nch = 4;
        v.assign(d.begin(), d.end());
        return v;
    }
    nch = straightAlphaRepresentable(img) ? 4 : 3;
    v.reserve(img.pixelCount() * static_cast<size_t>(nch));
    for (size_t i = 0; i < d.size(); i += 4) {
        if (nch == 3) {
            v.insert(v.end(), {d[i], d[i + 1], d[i + 2]});  // over black: the colour itself
        } else {
            const Rgba s = unpremultiply({d[i], d[i + 1], d[i + 2], d[i + 3]});
            v.insert(v.end(), s.begin(), s.end());
        }
    }
    return v;
}

void sinkToString(void* ctx, const void* bytes, size_t n) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(bytes), n);
}

float* allocFloats(void* ctx, size_t n) {
    auto* v = static_cast<std::vector<float>*>(ctx);
    v->resize(n);
    return v->data();
}

}  // namespace

void writeImage(const std::filesystem::path& path, const Image& img, const ImageWriteOptions& opt) {
    const std::string ext = lowerExtension(path);
    const int w = img.width(), h = img.height();
    std::string bytes;
    char err[1024] = {0};
    int rc = 0;
    if (ext == ".png" || ext == ".ppm" || ext == ".tga" || ext == ".bmp") {
        const bool sixteen = opt.png16 && ext == ".png";
        int nch = 4;
        const std::vector<float> v = integerFileChannels(img, opt.alpha, nch);
        // The values given are the file's values (already straight): no conversion by the codec.
        if (sixteen) {
            std::vector<uint16_t> buf(v.size());
            for (size_t i = 0; i < buf.size(); ++i) buf[i] = floatToUnorm16(v[i]);
            rc = imageIo().encode(path.c_str(), w, h, nch, TETRAST_U16, TETRAST_U16, buf.data(), 1,
                                  &sinkToString, &bytes, err, sizeof err);
        } else {
            std::vector<uint8_t> buf(v.size());
            for (size_t i = 0; i < buf.size(); ++i) buf[i] = floatToUnorm8(v[i]);
            rc = imageIo().encode(path.c_str(), w, h, nch, TETRAST_U8, TETRAST_U8, buf.data(), 1,
                                  &sinkToString, &bytes, err, sizeof err);
        }
    } else {
        rc = imageIo().encode(path.c_str(), w, h, 4, opt.exrHalf ? TETRAST_HALF : TETRAST_F32,
                              TETRAST_F32, img.data().data(), 0, &sinkToString, &bytes, err,
                              sizeof err);
    }
    if (rc != 0)
        throw InputError(FileLoc{path.string()}, std::string("cannot write image: ") + err);
    writeFileAtomically(path, bytes);
}

Image readImage(const std::filesystem::path& path, AlphaStorage alpha) {
    requireInputFile(path, "an image file");
    std::vector<float> buf;
    int w = 0, h = 0, nc = 0;
    char err[1024] = {0};
    if (imageIo().decode(path.c_str(), alpha == AlphaStorage::Stored ? 1 : 0, &w, &h, &nc,
                         &allocFloats, &buf, err, sizeof err) != 0)
        throw InputError(FileLoc{path.string()}, err);
    Image img(w, h);
    // 8- and 16-bit files: the codec converts k → k/(2^n−1) in float, which is our decode.
    for (size_t i = 0; i < img.pixelCount(); ++i) {
        const float* s = &buf[i * static_cast<size_t>(nc)];
        float* d = &img.data()[i * 4];
        const bool grey = nc <= 2;
        d[0] = s[0];
        d[1] = grey ? s[0] : s[1];
        d[2] = grey ? s[0] : s[2];
        d[3] = nc == 2 ? s[1] : (nc >= 4 ? s[3] : 1.f);
    }
    return img;
}

}  // namespace tetrast
