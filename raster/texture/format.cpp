// Texture format names (texture.h); the component layout queries are inline in texture.h, as
// the samplers call them per texel.
#include "raster/texture.h"
#include "raster/texture/internal.h"

namespace tetrast::raster {

template std::array<float, 4> expandBaseFormat<float>(BaseFormat, TexConsumer,
                                                      const std::array<float, 4>&) noexcept;
template std::array<double, 4> expandBaseFormat<double>(BaseFormat, TexConsumer,
                                                        const std::array<double, 4>&) noexcept;

}  // namespace tetrast::raster
