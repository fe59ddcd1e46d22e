// The scene's volume, carrier and morph objects (algorithm=slicing): values, located errors,
// the volume and carrier built from a grid scene.
#include "apps/scene/volume_scene.h"

#include <gtest/gtest.h>

#include <string>

#include "apps/scene/scene.h"

namespace tetrast::scene {
namespace {

std::string errorOf(const std::string& text) {
    try {
        const Scene s = parseScene(text, "v.json");
        const TetMesh m = loadSceneMesh(s);
        loadSceneVolume(s, m);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

const std::string kGrid =
    R"({"mesh": {"generate": "grid", "n": [4, 3, 3], "bounds": [[0, 0, 0], [3, 2, 2]],
         "field": {"type": "linear", "gradient": [1, 0, 0]}},
  "transfer_function": {"preset": "grey_ramp"},)";

TEST(VolumeScene, ValuesOfTheThreeObjects) {
    const Scene s = parseScene(kGrid + R"(
  "volume": {"range": [-1, 4]},
  "carrier": {"block": 2, "split": 6},
  "morph": {"type": "affine", "matrix": [[2, 0, 0], [0, 1, 0.5], [0, 0, 1]], "offset": [1, 2, 3]}
})",
                               "v.json");
    EXPECT_EQ(s.volume.block, 2);
    EXPECT_EQ(s.volume.split, 6);
    EXPECT_TRUE(s.volume.morph.affine);
    const glm::dvec3 X = s.volume.morph.apply({1, 1, 1});
    EXPECT_EQ(X, glm::dvec3(2 + 1, 1.5 + 2, 1 + 3));
    const SceneVolume v = loadSceneVolume(s, loadSceneMesh(s));
    EXPECT_EQ(v.volume.dims, (std::array<uint32_t, 3>{4, 3, 3}));
    EXPECT_EQ(v.volume.minValue, -1);
    EXPECT_EQ(v.volume.maxValue, 4);
    // blocks of 2: stops 0, 2, 3 in x, 0, 2 in y and z: 2 × 1 × 1 blocks of 6 tets
    EXPECT_EQ(v.carrier.tets.size(), 12u);
}

TEST(VolumeScene, BadKeysAreLocated) {
    EXPECT_NE(errorOf(kGrid + "\n\"carrier\": {\"block\": 0}}")
                  .find("v.json:4: key 'carrier.block': expected an integer in [1, 1024], got 0"),
              std::string::npos)
        << errorOf(kGrid + "\n\"carrier\": {\"block\": 0}}");
    EXPECT_NE(errorOf(kGrid + "\n\"carrier\": {\"blok\": 2}}").find("did you mean 'block'"),
              std::string::npos);
    EXPECT_NE(errorOf(kGrid + "\n\"morph\": {\"type\": \"landmark\"}}")
                  .find("key 'morph.type': unknown morph type 'landmark'"),
              std::string::npos);
    const std::string fold = errorOf(
        kGrid + "\n\"morph\": {\"type\": \"affine\", \"matrix\": [[-1,0,0],[0,1,0],[0,0,1]]}}");
    EXPECT_NE(fold.find("v.json:4: key 'morph.matrix': the matrix has determinant -1"),
              std::string::npos)
        << fold;
    EXPECT_NE(errorOf(kGrid + "\n\"volume\": {\"range\": [1, 2]}}")
                  .find("key 'volume.range': [1, 2] must contain the data's range [0, 3]"),
              std::string::npos)
        << errorOf(kGrid + "\n\"volume\": {\"range\": [1, 2]}}");
}

TEST(VolumeScene, AMeshThatIsNotAGridIsALocatedError) {
    const std::string e = errorOf(
        R"({"mesh": {"generate": "torus", "segments": [8, 6], "field": "sphere"},
  "transfer_function": {"preset": "grey_ramp"}})");
    EXPECT_NE(e.find("v.json:1: key 'mesh': mesh: the mesh points are not a regular grid"),
              std::string::npos)
        << e;
}

}  // namespace
}  // namespace tetrast::scene
