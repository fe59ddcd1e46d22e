// F16C availability (half_f16c.h).
#include "raster/half_f16c.h"

namespace tetrast::raster {

bool f16cAvailable() noexcept {
#if TETRAST_HAVE_F16C_CODE
    // libgcc's CPU model reports F16C and AVX only where the OS saves the YMM state (XGETBV).
    static const bool available = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx") && __builtin_cpu_supports("f16c");
    }();
    return available;
#else
    return false;
#endif
}

}  // namespace tetrast::raster
