// The embedded GPU program texts (tetra/programs.h) are exactly the files in tetra/programs/.
#include "tetra/programs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace tetrast::tetra {
namespace {

namespace fs = std::filesystem;

TEST(Programs, EveryFileInTheSourceTreeIsEmbeddedVerbatim) {
    const fs::path dir = fs::path(TETRAST_SOURCE_DIR) / "tetra" / "programs";
    std::vector<std::string> expected;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if (ext != ".vp" && ext != ".fp" && ext != ".ts" && ext != ".rc") continue;
        expected.push_back(e.path().filename().string());
        std::ifstream in(e.path(), std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        EXPECT_EQ(std::string(programText(expected.back())), ss.str()) << expected.back();
    }
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(programNames(), expected);
}

TEST(Programs, UnknownNameIsAnErrorListingTheKnownOnes) {
    try {
        (void)programText("no_such_program.vp");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("no_such_program.vp"), std::string::npos) << what;
        for (const std::string& n : programNames())
            EXPECT_NE(what.find(n), std::string::npos) << what;
    }
}

}  // namespace
}  // namespace tetrast::tetra
