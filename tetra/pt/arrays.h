// The per-frame vertex arrays of the PT variants (tetra/pt), leased from the render context's
// scratch pools (tetra/context_caches.h) so a render loop reuses the same, already faulted-in
// buffers (~40 MB for Blunt Fin). Every element a draw reads is written by its frame.
#pragma once

#include <cstdint>
#include <vector>

#include "tetra/frame.h"

namespace tetrast::tetra::detail {

// pt/classic, pt/stein, pt/preint: 5 vertices per drawn-list slot (thick vertex + 4 corners).
struct FanArrays {
    std::vector<double> pos, color, tex;
    std::vector<uint8_t> triCount;
    std::vector<FanTriangles> tri;
    std::vector<uint8_t> ptClass;
    std::vector<uint32_t> indices;
};

// pt/kraus: the object-space split's front and back points and scalars, 5 vertices per slot.
struct KrausArrays {
    std::vector<double> front, back, scal;
    std::vector<uint8_t> count, ptClass;
    std::vector<FanTriangles> piece;
    std::vector<uint32_t> indices;
};

}  // namespace tetrast::tetra::detail
