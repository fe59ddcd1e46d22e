#include <gtest/gtest.h>

#include "core/parallel.h"

int main(int argc, char** argv) {
    tetrast::tuneAllocator();
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
