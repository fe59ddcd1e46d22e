#include <gtest/gtest.h>

#include <cstdlib>

#include "core/parallel.h"

int main(int argc, char** argv) {
    tetrast::tuneAllocator();
    // The image module by its path (unless the caller names one): a test binary lives one
    // folder below it, and under ASan dlopen's caller is the sanitizer runtime, whose run path
    // does not name the build folder. The CLI processes the tests start inherit it.
    ::setenv("TETRAST_IMAGEIO", TETRAST_IMAGEIO_MODULE, 0);
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
