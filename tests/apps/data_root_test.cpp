// The data root and "data:" scene paths (apps/scene/data_root.h, docs/scene-format.md
// "Paths"): the repository's data/ by default, $TETRAST_DATA when set, located errors for a
// missing data file or a path that is not relative.
#include "apps/scene/data_root.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "apps/scene/scene.h"
#include "test_data.h"

namespace tetrast::scene {
namespace {

namespace fs = std::filesystem;

// Sets (or, with nullopt, unsets) $TETRAST_DATA for one test and restores it afterwards.
class DataEnv {
  public:
    explicit DataEnv(const std::optional<std::string>& value) {
        if (const char* old = std::getenv("TETRAST_DATA")) old_ = old;
        if (value)
            ::setenv("TETRAST_DATA", value->c_str(), 1);
        else
            ::unsetenv("TETRAST_DATA");
    }
    ~DataEnv() {
        if (old_)
            ::setenv("TETRAST_DATA", old_->c_str(), 1);
        else
            ::unsetenv("TETRAST_DATA");
    }
    DataEnv(const DataEnv&) = delete;
    DataEnv& operator=(const DataEnv&) = delete;

  private:
    std::optional<std::string> old_;
};

std::string sceneWithFile(const std::string& file) {
    return R"({"mesh": {"file": ")" + file +
           R"("}, "transfer_function": {"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 1]]}})";
}

std::string errorOf(const std::string& text) {
    try {
        parseScene(text, "s.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

TEST(DataRoot, DefaultsToTheRepositoryDataFolder) {
    const DataEnv env(std::nullopt);
    EXPECT_EQ(fs::path(dataRoot().dir), test::sourceDir() / "data");
    EXPECT_EQ(dataRoot().origin, "the repository's data/");
    // An empty $TETRAST_DATA counts as unset.
    const DataEnv empty(std::string{});
    EXPECT_EQ(fs::path(dataRoot().dir), test::sourceDir() / "data");
}

TEST(DataRoot, DataPathsResolveUnderTheRootWhereverTheSceneIs) {
    const DataEnv env(std::nullopt);
    const Scene s = parseScene(sceneWithFile("data:spx/spx.vtk"), "/nowhere/at/all/s.json");
    EXPECT_EQ(s.mesh["file"].get<std::string>(),
              (test::sourceDir() / "data" / "spx" / "spx.vtk").lexically_normal().string());
}

TEST(DataRoot, EnvironmentVariableOverridesTheRepository) {
    const fs::path root = fs::path(::testing::TempDir()) / "tetrast_data_root_test";
    fs::create_directories(root / "sub");
    std::ofstream(root / "sub" / "m.vtk") << "not read by the parser\n";
    const DataEnv env(root.string());
    EXPECT_EQ(dataRoot().origin, "$TETRAST_DATA");
    const Scene s = parseScene(sceneWithFile("data:sub/m.vtk"), "s.json");
    EXPECT_EQ(s.mesh["file"].get<std::string>(),
              fs::absolute(root / "sub" / "m.vtk").lexically_normal().string());
    // The repository's copy is not used as a fallback: spx is not under this root.
    EXPECT_EQ(errorOf(sceneWithFile("data:spx/spx.vtk")),
              "s.json:1: key 'mesh.file': data file 'spx/spx.vtk' not found in the data root " +
                  root.string() + " ($TETRAST_DATA)");
    fs::remove_all(root);
}

TEST(DataRoot, MissingOrAbsoluteDataPathsAreLocatedErrors) {
    const DataEnv env(std::nullopt);
    EXPECT_EQ(errorOf(sceneWithFile("data:spx/nope.vtk")),
              "s.json:1: key 'mesh.file': data file 'spx/nope.vtk' not found in the data root " +
                  (test::sourceDir() / "data").string() + " (the repository's data/)");
    EXPECT_EQ(errorOf(sceneWithFile("data:/etc/passwd")),
              "s.json:1: key 'mesh.file': expected a path relative to the data root after "
              "'data:', got '/etc/passwd'");
    EXPECT_EQ(errorOf(sceneWithFile("data:")),
              "s.json:1: key 'mesh.file': expected a path relative to the data root after "
              "'data:', got ''");
}

}  // namespace
}  // namespace tetrast::scene
