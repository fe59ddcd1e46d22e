// Texture format names (texture.h); the component layout queries are inline in texture.h, as
// the samplers call them per texel.
#include "raster/texture.h"
#include "raster/texture/internal.h"

namespace tetrast::raster {

const char* toString(TexFormat f) {
    switch (f) {
        case TexFormat::RGBA8:
            return "RGBA8";
        case TexFormat::LA8:
            return "LUMINANCE8_ALPHA8";
        case TexFormat::L8:
            return "LUMINANCE8";
        case TexFormat::A8:
            return "ALPHA8";
        case TexFormat::I8:
            return "INTENSITY8";
        case TexFormat::HILO16:
            return "HILO16";
        case TexFormat::SIGNED_HILO16:
            return "SIGNED_HILO16";
        case TexFormat::SIGNED_RGBA8:
            return "SIGNED_RGBA8";
        case TexFormat::RGBA16F:
            return "RGBA16F";
        case TexFormat::RGBA32F:
            return "RGBA32F";
        case TexFormat::DSDT8:
            return "DSDT8";
        case TexFormat::DSDT8_MAG8:
            return "DSDT8_MAG8";
        case TexFormat::DSDT8_MAG8_INTENSITY8:
            return "DSDT8_MAG8_INTENSITY8";
    }
    return "?";
}
const char* toString(WrapMode w) {
    switch (w) {
        case WrapMode::Repeat:
            return "REPEAT";
        case WrapMode::Clamp:
            return "CLAMP";
        case WrapMode::ClampToEdge:
            return "CLAMP_TO_EDGE";
        case WrapMode::ClampToBorder:
            return "CLAMP_TO_BORDER";
        case WrapMode::MirroredRepeat:
            return "MIRRORED_REPEAT";
    }
    return "?";
}
const char* toString(TexFilter f) {
    switch (f) {
        case TexFilter::Nearest:
            return "NEAREST";
        case TexFilter::Linear:
            return "LINEAR";
        case TexFilter::NearestMipmapNearest:
            return "NEAREST_MIPMAP_NEAREST";
        case TexFilter::LinearMipmapNearest:
            return "LINEAR_MIPMAP_NEAREST";
        case TexFilter::NearestMipmapLinear:
            return "NEAREST_MIPMAP_LINEAR";
        case TexFilter::LinearMipmapLinear:
            return "LINEAR_MIPMAP_LINEAR";
    }
    return "?";
}

template std::array<float, 4> expandBaseFormat<float>(BaseFormat, TexConsumer,
                                                      const std::array<float, 4>&) noexcept;
template std::array<double, 4> expandBaseFormat<double>(BaseFormat, TexConsumer,
                                                        const std::array<double, 4>&) noexcept;

}  // namespace tetrast::raster
