// Test helpers: where the real data sets live. The data root is the scene loader's
// (apps/scene/data_root.h: $TETRAST_DATA when set, else the repository's data/), so a test
// and the scene it loads always read the same files. The data sets ship with the repository:
// a test that needs one fails, saying where it looked, when it is missing.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "apps/scene/data_root.h"

namespace tetrast::test {

inline std::filesystem::path dataDir() { return scene::dataRoot().dir; }

// Full path of a data file, or an empty path when it is missing.
inline std::filesystem::path dataFile(const std::string& rel) {
    const auto p = dataDir() / rel;
    return std::filesystem::exists(p) ? p : std::filesystem::path{};
}

inline std::filesystem::path sourceDir() { return TETRAST_SOURCE_DIR; }

}  // namespace tetrast::test

// Fails the current test when the data file is missing, naming the data root and its origin.
#define TETRAST_REQUIRE_DATA(var, rel)                                                        \
    const std::filesystem::path var = ::tetrast::test::dataFile(rel);                         \
    if (var.empty())                                                                          \
    GTEST_FAIL() << "real data set '" << (rel) << "' not found in the data root "             \
                 << ::tetrast::test::dataDir() << " (" << ::tetrast::scene::dataRoot().origin \
                 << "); the repository ships it in data/"
