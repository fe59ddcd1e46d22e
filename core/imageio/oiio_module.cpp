// libtetrast_imageio.so: the image codecs (OpenImageIO) behind the C interface of
// image_io_module.h. Encoding goes to memory through an IOProxy where the format supports
// one; otherwise OpenImageIO writes a private temporary file whose bytes are passed on and
// which is then removed. Either way the caller does all writing to the user's path.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "core/imageio/image_io_module.h"

namespace {

namespace OIIO = OIIO_NAMESPACE;

void setError(char* err, size_t errlen, const std::string& msg) {
    if (errlen == 0) return;
    std::snprintf(err, errlen, "%s", msg.c_str());
}

OIIO::TypeDesc typeOf(int t) {
    switch (t) {
        case TETRAST_U8:
            return OIIO::TypeDesc::UINT8;
        case TETRAST_U16:
            return OIIO::TypeDesc::UINT16;
        case TETRAST_HALF:
            return OIIO::TypeDesc::HALF;
        default:
            return OIIO::TypeDesc::FLOAT;
    }
}

std::string extensionOf(const std::string& name) {
    const size_t dot = name.find_last_of('.');
    const size_t slash = name.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    return name.substr(dot);
}

// Writes through `out` to `target` (a file name, or an IOProxy when proxy is set).
bool writeWith(OIIO::ImageOutput& out, const std::string& target, const OIIO::ImageSpec& spec,
               OIIO::TypeDesc data, const void* pixels, std::string& msg) {
    if (!out.open(target, spec)) {
        msg = "cannot encode: " + out.geterror();
        return false;
    }
    if (!out.write_image(data, pixels)) {
        msg = "cannot encode: " + out.geterror();
        return false;
    }
    if (!out.close()) {
        msg = "cannot encode: " + out.geterror();
        return false;
    }
    return true;
}

int encode(const char* name, int w, int h, int nch, int fileType, int dataType, const void* pixels,
           int unassociated, TetrastSink sink, void* ctx, char* err, size_t errlen) {
    const std::string ext = extensionOf(name);
    auto out = OIIO::ImageOutput::create(std::string(name));  // chosen by the extension
    if (!out) {
        setError(err, errlen, "no writer for extension '" + ext + "' (" + OIIO::geterror() + ")");
        return 1;
    }
    OIIO::ImageSpec spec(w, h, nch, typeOf(fileType));
    if (unassociated) spec.attribute("oiio:UnassociatedAlpha", 1);
    spec.attribute("oiio:ColorSpace", "Linear");
    std::string msg;
    if (out->supports("ioproxy")) {
        std::vector<unsigned char> bytes;
        OIIO::Filesystem::IOVecOutput proxy(bytes);
        out->set_ioproxy(&proxy);
        if (!writeWith(*out, name, spec, typeOf(dataType), pixels, msg)) {
            setError(err, errlen, msg);
            return 1;
        }
        sink(ctx, bytes.data(), bytes.size());
        return 0;
    }
    const char* dir = std::getenv("TMPDIR");
    std::string tmp = std::string(dir && *dir ? dir : "/tmp") + "/tetrast-image-XXXXXX" + ext;
    const int fd = mkstemps(tmp.data(), static_cast<int>(ext.size()));
    if (fd < 0) {
        setError(err, errlen, "cannot create a temporary file for encoding: " + tmp);
        return 1;
    }
    ::close(fd);
    const bool ok = writeWith(*out, tmp, spec, typeOf(dataType), pixels, msg);
    if (ok) {
        std::ifstream in(tmp, std::ios::binary);
        const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                      std::istreambuf_iterator<char>()};
        sink(ctx, bytes.data(), bytes.size());
    }
    std::remove(tmp.c_str());
    if (!ok) setError(err, errlen, msg);
    return ok ? 0 : 1;
}

int decode(const char* path, int storedValues, int* w, int* h, int* nch, TetrastAlloc alloc,
           void* ctx, char* err, size_t errlen) {
    OIIO::ImageSpec config;
    if (storedValues) config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        setError(err, errlen, "cannot read image: " + OIIO::geterror());
        return 1;
    }
    const OIIO::ImageSpec& spec = in->spec();
    *w = spec.width;
    *h = spec.height;
    *nch = spec.nchannels;
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels < 1) {
        setError(err, errlen, "image has no pixels");
        return 1;
    }
    const size_t n = static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height) *
                     static_cast<size_t>(spec.nchannels);
    float* buf = alloc(ctx, n);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf)) {
        setError(err, errlen, "cannot read pixels: " + in->geterror());
        return 1;
    }
    in->close();
    return 0;
}

const TetrastImageIoApi kApi{TETRAST_IMAGEIO_ABI, &encode, &decode};

}  // namespace

extern "C" __attribute__((visibility("default"))) const TetrastImageIoApi* tetrast_imageio_api() {
    return &kApi;
}
