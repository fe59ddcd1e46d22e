// Texture storage and upload (texture.h, docs/pipeline.md §5.1).
#include <fmt/format.h>

#include <cstring>

#include "core/error.h"
#include "raster/texture.h"

namespace tetrast::raster {

Texture::Texture(TexTarget target, TexFormat format, int width, int height, int depth)
    : target_(target), format_(format), size_{width, height, depth} {
    const int dims = target == TexTarget::Tex1D ? 1 : target == TexTarget::Tex3D ? 3 : 2;
    const int maxSize = target == TexTarget::Tex3D ? 1024 : 4096;
    static const char* kAxis[3] = {"width", "height", "depth"};
    if (target == TexTarget::CubeMap && (width != height || depth != 6))
        throw InputError(fmt::format(
            "cube map texture {}x{}x{}: expected square faces and depth 6 (the faces +X, -X, "
            "+Y, -Y, +Z, -Z)",
            width, height, depth));
    for (int a = 0; a < 3; ++a) {
        const int n = size_[static_cast<size_t>(a)];
        if (target == TexTarget::CubeMap && a == 2) continue;  // the 6 faces
        if (a < dims) {
            if (n < 1 || n > maxSize)
                throw InputError(
                    fmt::format("texture {} = {}: expected 1..{}", kAxis[a], n, maxSize));
        } else if (n != 1) {
            throw InputError(fmt::format("texture {} = {}: a {}D texture has {} 1", kAxis[a], n,
                                         dims, kAxis[a]));
        }
    }
    const size_t bytes = texelCount() * texelBytes(format);
    constexpr size_t kMaxBytes = size_t{1} << 31;  // 2 GiB: a clear error, not a bad_alloc
    if (bytes > kMaxBytes)
        throw InputError(
            fmt::format("texture {}x{}x{} {} needs {} MiB: more than the {} MiB "
                        "limit of one texture",
                        width, height, depth, toString(format), bytes >> 20, kMaxBytes >> 20));
    data_.assign(bytes, 0);
}

size_t Texture::texelCount() const {
    return static_cast<size_t>(size_[0]) * static_cast<size_t>(size_[1]) *
           static_cast<size_t>(size_[2]);
}

void Texture::uploadFloat(std::span<const float> values, const TextureKnobs& knobs) {
    const size_t nc = static_cast<size_t>(componentCount(format_));
    if (values.size() != texelCount() * nc)
        throw InputError(fmt::format(
            "texture upload ({}, {}x{}x{}): expected {} floats ({} per "
            "texel), got {}",
            toString(format_), size_[0], size_[1], size_[2], texelCount() * nc, nc, values.size()));
    for (size_t i = 0; i < values.size(); ++i) {
        const float v = values[i];
        if (v != v)
            throw InputError(fmt::format("texture upload ({}): texel {} component {} is NaN",
                                         toString(format_), i / nc, i % nc));
        uint8_t* dst = data_.data() + i * static_cast<size_t>(componentBits(format_) / 8);
        switch (format_) {
            case TexFormat::RGBA8:
            case TexFormat::LA8:
            case TexFormat::L8:
            case TexFormat::A8:
            case TexFormat::I8:
                *dst = encodeUnorm8(v, knobs.uploadRound);  // = encodeUnorm(v, 8), float path
                break;
            case TexFormat::SIGNED_RGBA8:
            case TexFormat::DSDT8: {
                const auto c = static_cast<int8_t>(
                    encodeSnorm(static_cast<double>(v), 8, knobs.signedDecode, knobs.uploadRound));
                std::memcpy(dst, &c, 1);
                break;
            }
            case TexFormat::DSDT8_MAG8:
            case TexFormat::DSDT8_MAG8_INTENSITY8:
                if (isSignedComponent(format_, static_cast<int>(i % nc))) {
                    const auto c = static_cast<int8_t>(encodeSnorm(
                        static_cast<double>(v), 8, knobs.signedDecode, knobs.uploadRound));
                    std::memcpy(dst, &c, 1);
                } else {
                    *dst = encodeUnorm8(v, knobs.uploadRound);
                }
                break;
            case TexFormat::HILO16: {
                const uint16_t c = encodeUnorm16(v, knobs.uploadRound);
                std::memcpy(dst, &c, 2);
                break;
            }
            case TexFormat::SIGNED_HILO16: {
                const auto c = static_cast<int16_t>(
                    encodeSnorm(static_cast<double>(v), 16, knobs.signedDecode, knobs.uploadRound));
                std::memcpy(dst, &c, 2);
                break;
            }
            case TexFormat::RGBA16F: {
                const uint16_t h = encodeHalf(v);
                std::memcpy(dst, &h, 2);
                break;
            }
            case TexFormat::RGBA32F:
                std::memcpy(dst, &v, 4);
                break;
        }
    }
}

void Texture::uploadRaw(std::span<const uint8_t> bytes) {
    if (bytes.size() != data_.size())
        throw InputError(fmt::format("texture raw upload ({}, {}x{}x{}): expected {} bytes, got {}",
                                     toString(format_), size_[0], size_[1], size_[2], data_.size(),
                                     bytes.size()));
    std::memcpy(data_.data(), bytes.data(), bytes.size());
}

}  // namespace tetrast::raster
