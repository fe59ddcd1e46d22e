// Texture format metadata: names, base formats, component layout (texture.h).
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

BaseFormat baseFormat(TexFormat f) noexcept {
    switch (f) {
        case TexFormat::RGBA8:
        case TexFormat::SIGNED_RGBA8:
        case TexFormat::RGBA16F:
        case TexFormat::RGBA32F:
            return BaseFormat::Rgba;
        case TexFormat::LA8:
            return BaseFormat::LuminanceAlpha;
        case TexFormat::L8:
            return BaseFormat::Luminance;
        case TexFormat::A8:
            return BaseFormat::Alpha;
        case TexFormat::I8:
            return BaseFormat::Intensity;
        case TexFormat::HILO16:
        case TexFormat::SIGNED_HILO16:
        case TexFormat::DSDT8:  // two signed components, never a colour: as HILO
            return BaseFormat::Hilo;
        case TexFormat::DSDT8_MAG8:
            return BaseFormat::DsdtMag;
        case TexFormat::DSDT8_MAG8_INTENSITY8:
            return BaseFormat::DsdtMagIntensity;
    }
    return BaseFormat::Rgba;
}
int componentCount(TexFormat f) noexcept {
    switch (baseFormat(f)) {
        case BaseFormat::Rgba:
        case BaseFormat::DsdtMagIntensity:
            return 4;
        case BaseFormat::DsdtMag:
            return 3;
        case BaseFormat::LuminanceAlpha:
        case BaseFormat::Hilo:
            return 2;
        default:
            return 1;
    }
}
bool isSignedFormat(TexFormat f) noexcept {
    return f == TexFormat::SIGNED_HILO16 || f == TexFormat::SIGNED_RGBA8 || f == TexFormat::DSDT8 ||
           f == TexFormat::DSDT8_MAG8 || f == TexFormat::DSDT8_MAG8_INTENSITY8;
}
bool isSignedComponent(TexFormat f, int c) noexcept {
    if (f == TexFormat::DSDT8_MAG8 || f == TexFormat::DSDT8_MAG8_INTENSITY8) return c < 2;
    return isSignedFormat(f);
}
bool isFloatFormat(TexFormat f) noexcept {
    return f == TexFormat::RGBA16F || f == TexFormat::RGBA32F;
}
int componentBits(TexFormat f) noexcept {
    switch (f) {
        case TexFormat::HILO16:
        case TexFormat::SIGNED_HILO16:
        case TexFormat::RGBA16F:
            return 16;
        case TexFormat::RGBA32F:
            return 32;
        default:
            return 8;
    }
}
size_t texelBytes(TexFormat f) noexcept {
    return static_cast<size_t>(componentCount(f) * componentBits(f) / 8);
}

template std::array<float, 4> expandBaseFormat<float>(BaseFormat, TexConsumer,
                                                      const std::array<float, 4>&) noexcept;
template std::array<double, 4> expandBaseFormat<double>(BaseFormat, TexConsumer,
                                                        const std::array<double, 4>&) noexcept;

}  // namespace tetrast::raster
