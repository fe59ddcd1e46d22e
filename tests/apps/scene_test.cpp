// Scene loader: values of a full scene, located errors (typo, wrong type, missing field,
// bad values), fit framing, shipped scenes.
#include "apps/scene/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <numbers>
#include <string>

#include "apps/scene/experiment.h"
#include "test_data.h"

namespace tetrast::scene {
namespace {

namespace fs = std::filesystem;

std::string errorOf(const std::string& text, const std::string& name = "s.json") {
    try {
        parseScene(text, name);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

const char* kFull = R"({
  "description": "everything",
  "mesh": {"generate": "grid", "n": [5, 4, 3], "bounds": [[-1, -2, -3], [1, 2, 3]],
           "field": {"type": "linear", "gradient": [0, 0, 1], "offset": 3}, "split": 6,
           "scalar": "height"},
  "transfer_function": {"points": [[0, 0, 0, 0, 0], [6, 1, 0.5, 0.25, 2]]},
  "model": {"type": "emission_absorption",
            "lighting": {"ambient": 0.1, "diffuse": 0.9, "direction": [0, 0, 2]},
            "depth_cue": {"near": 1, "far": 5, "far_factor": 0.25}},
  "camera": {"projection": "orthographic", "eye": [0, 0, 10], "target": [0, 0, 0],
             "up": [0, 1, 0], "height": 4, "near": 1, "far": 20},
  "image": {"width": 320, "height": 200, "background": [0.1, 0.2, 0.3, 1]},
  "variant": {"algorithm": "pt", "method": "kraus", "anything": [1, 2]},
  "profile": "nv3x",
  "set": {"filter.weight_bits": 8, "blend.x": 0.5, "fb": "rgba16f", "flag": true}
})";

TEST(Scene, FullSceneValues) {
    const Scene s = parseScene(kFull, "/tmp/x/full.json");
    EXPECT_EQ(s.description, "everything");
    EXPECT_EQ(s.tf.points().size(), 2u);
    EXPECT_EQ(s.tf.points()[1].tau, 2.0);
    EXPECT_EQ(s.optics.model, OpticalModel::EmissionAbsorption);
    ASSERT_TRUE(s.optics.lighting.has_value());
    EXPECT_EQ(s.optics.lighting->ambient, 0.1);
    EXPECT_EQ(s.optics.lighting->lightDir, glm::dvec3(0, 0, 1));
    ASSERT_TRUE(s.optics.depthCue.has_value());
    EXPECT_EQ(s.optics.depthCue->farFactor, 0.25);
    const Camera& c = s.camera.camera;
    EXPECT_FALSE(s.camera.fit);
    EXPECT_EQ(c.projection, Projection::Orthographic);
    EXPECT_EQ(c.orthoHeight, 4.0);
    EXPECT_EQ(c.width, 320);
    EXPECT_EQ(c.height, 200);
    EXPECT_EQ(c.zNear, 1.0);
    EXPECT_EQ(c.zFar, 20.0);
    EXPECT_EQ(s.background, (Rgba{0.1f, 0.2f, 0.3f, 1.0f}));
    EXPECT_EQ(s.variant["method"], "kraus");
    EXPECT_EQ(s.profile, "nv3x");
    EXPECT_EQ(s.set.at("filter.weight_bits"), "8");
    EXPECT_EQ(s.set.at("blend.x"), "0.5");
    EXPECT_EQ(s.set.at("fb"), "rgba16f");
    EXPECT_EQ(s.set.at("flag"), "true");
    EXPECT_EQ(s.lines.at("/variant/method"), 13);
    EXPECT_EQ(s.lines.at("/set/fb"), 15);

    tetra::LoadReport rep;
    const TetMesh m = loadSceneMesh(s, &rep);
    EXPECT_EQ(m.vertexCount(), 60u);
    EXPECT_EQ(m.tetCount(), 4u * 3u * 2u * 6u);
    EXPECT_EQ(rep.tetsRead, m.tetCount());
    EXPECT_EQ(m.fields[static_cast<size_t>(m.activeField)].name, "height");
    for (uint32_t v = 0; v < m.vertexCount(); ++v)
        EXPECT_DOUBLE_EQ(m.scalar()[v], m.position(v).z + 3.0);
    // Not fitted: the camera is the scene's.
    EXPECT_EQ(sceneCamera(s, m).eye, glm::dvec3(0, 0, 10));
}

TEST(Scene, ErrorsNameTheLine) {
    struct Case {
        std::string text, expect;
    };
    const std::string tf = R"("transfer_function": {"preset": "hot"})";
    const Case cases[] = {
        // A typo in a key, with a suggestion.
        {"{\n\"mesh\": {\"generate\": \"grid\"},\n" + tf + ",\n\"imgae\": {}\n}",
         "s.json:4: key 'imgae': unknown key in the scene (did you mean 'image'?"},
        {"{\"mesh\": {\"generate\": \"grid\",\n \"nn\": 4},\n" + tf + "}",
         "s.json:2: key 'mesh.nn': unknown key in 'mesh' (did you mean 'n'?"},
        // Wrong types.
        {"{\"mesh\": {\"generate\": \"grid\"},\n" + tf + ",\n\"image\": {\n\"width\": \"wide\"}}",
         "s.json:4: key 'image.width': expected an integer, got string \"wide\""},
        {"{\"mesh\": {\"generate\": \"grid\",\n\"n\": [4, 4.5, 4]},\n" + tf + "}",
         "s.json:2: key 'mesh.n[1]': expected an integer, got number 4.5"},
        {"{\"mesh\": {\"generate\": \"grid\"},\n\"transfer_function\": {\"points\": [[0,0,0,0,0],\n"
         "[1, 1, 1, 1]]}}",
         "s.json:3: key 'transfer_function.points[1]': expected an array of 5 numbers"},
        // Missing fields.
        {"{\n\"mesh\": {\"generate\": \"grid\"}\n}",
         "s.json:1: key 'transfer_function': missing required key"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf + ",\n\"camera\": {\"target\": [0,0,0]}}",
         "s.json:2: key 'camera.eye': missing (required in 'camera')"},
        {"{\"mesh\": {\"plot3d\": {\n\"q\": \"q.bin\"}}, " + tf + "}",
         "s.json:1: key 'mesh.plot3d.xyz': missing (required in 'mesh.plot3d')"},
        {"{\"mesh\": {}, " + tf + "}", "key 'mesh': needs exactly one mesh source"},
        // Bad values.
        {"{\"mesh\": {\"generate\": \"grid\",\n\"split\": 7}, " + tf + "}",
         "s.json:2: key 'mesh.split': expected an integer in [5, 6], got 7"},
        {"{\"mesh\": {\"generate\": \"cube\"}, " + tf + "}",
         "key 'mesh.generate': unknown generator 'cube' (expected one of: grid, torus"},
        {"{\"mesh\": {\"generate\": \"gear\", \"split\": 5}, " + tf + "}",
         "key 'mesh.split': does not apply to generate 'gear'"},
        {"{\"mesh\": {\"file\": \"a.vtk\", \"generate\": \"grid\"}, " + tf + "}",
         "key 'mesh.generate': conflicts with 'file'"},
        {"{\"mesh\": {\"file\": \"a.stl\"}, " + tf + "}", "use \"surface\""},
        {"{\"mesh\": {\"generate\": \"grid\", \"field\": {\"type\": \"orbit\"}}, " + tf + "}",
         "key 'mesh.field.type': unknown field type 'orbit'"},
        {"{\"mesh\": {\"generate\": \"grid\", \"field\": {\"type\": \"sphere\", \"gradient\": "
         "[1,0,0]}}, " +
             tf + "}",
         "key 'mesh.field.gradient': does not apply to field type 'sphere'"},
        {"{\"mesh\": {\"generate\": \"grid\"}, \"transfer_function\": {\"points\": "
         "[[1,0,0,0,0],[0,0,0,0,0]]}}",
         "key 'transfer_function.points[1]': s = 0 is below the previous point's s = 1"},
        {"{\"mesh\": {\"generate\": \"grid\"}, \"transfer_function\": {\"points\": "
         "[[0,0,0,0,-1]]}}",
         "tau must be >= 0"},
        {"{\"mesh\": {\"generate\": \"grid\"}, \"transfer_function\": {\"preset\": \"neon\"}}",
         "unknown transfer-function preset 'neon' (expected one of: grey_ramp, hot"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf + ", \"model\": \"mipp\"}",
         "key 'model': unknown optical model 'mipp'"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf + ", \"model\": \"isosurface\"}",
         "needs isovalues"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf +
             ", \"model\": {\"type\": \"emission\", \"unit_length\": 2}}",
         "key 'model.unit_length': does not apply to model 'emission'"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf +
             ", \"camera\": {\"eye\": [0,0,1], \"target\": [0,0,0], \"fov_y_deg\": 200}}",
         "key 'camera.fov_y_deg': expected a field of view in [0.01, 179]"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf +
             ", \"camera\": {\"eye\": [0,0,1], \"target\": [0,0,1]}}",
         "key 'camera': camera: eye and target coincide"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf +
             ", \"camera\": {\"fit\": true, \"eye\": [0,0,1]}}",
         "key 'camera.eye': does not apply to a fitted camera"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf +
             ", \"camera\": {\"projection\": \"orthographic\", \"eye\": [0,0,1], \"target\": "
             "[0,0,0], \"height\": 2, \"fov_y_deg\": 30}}",
         "key 'camera.fov_y_deg': does not apply to an orthographic camera"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf +
             ", \"camera\": {\"fit\": true, \"elevation_deg\": 90}}",
         "expected an elevation in (-90, 90)"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf +
             ", \"image\": {\"background\": [1, 0, 0, 0.5]}}",
         "key 'image.background[0]': background is premultiplied"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf + ", \"profile\": \"gf4\"}",
         "key 'profile': unknown profile 'gf4' (expected one of: gf3, nv3x, nv40, exact)"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf + ", \"set\": {\"a\": [1]}}",
         "key 'set.a': expected a string, number or boolean knob value"},
        {"{\"mesh\": {\"generate\": \"grid\"}, " + tf + ", \"variant\": 3}",
         "key 'variant': expected an object"},
        {"[1, 2]", "s.json:1: expected a scene object at the top level"},
        // Syntax errors come from the JSON parser with line and column.
        {"{\n\"mesh\": {\"generate\": \"grid\"},,\n}", "s.json:2: column 30:"},
    };
    for (const Case& c : cases) {
        const std::string e = errorOf(c.text);
        EXPECT_NE(e.find(c.expect), std::string::npos) << "scene: " << c.text << "\nerror: " << e;
    }
}

TEST(Scene, PathsAreRelativeToTheSceneFile) {
    const Scene s = parseScene(
        R"({"mesh": {"plot3d": {"xyz": "../data/x.bin", "q": "q.bin"}, "split": 6},
            "transfer_function": {"preset": "grey_ramp", "range": [0, 5], "tau_scale": 2}})",
        "/scenes/sub/a.json");
    EXPECT_EQ(s.mesh["plot3d"]["xyz"], "/scenes/data/x.bin");
    EXPECT_EQ(s.mesh["plot3d"]["q"], "/scenes/sub/q.bin");
    EXPECT_EQ(s.mesh["split"], 6);
    ASSERT_EQ(s.tf.points().size(), 2u);
    EXPECT_EQ(s.tf.points()[1].s, 5.0);
    EXPECT_EQ(s.tf.points()[1].tau, 2.0);
}

TEST(Scene, RelativeSceneNamesGiveAbsolutePaths) {
    const std::string text =
        R"({"mesh": {"file": "../m/x.vtk"}, "transfer_function": {"preset": "hot"}})";
    const Scene s = parseScene(text, "rel/dir/a.json");
    const std::string expect = fs::absolute("rel/m/x.vtk").lexically_normal().string();
    EXPECT_EQ(s.mesh["file"], expect);
    // Validating the kept object again (as loadSceneMesh does) keeps the same path.
    const Scene u = parseScene(
        nlohmann::json({{"mesh", s.mesh}, {"transfer_function", {{"preset", "hot"}}}}).dump(),
        "other/c.json");
    EXPECT_EQ(u.mesh["file"], expect);
}

TEST(Scene, IsosurfaceAndMipModels) {
    const Scene iso = parseScene(R"({"mesh": {"generate": "grid"},
        "model": {"type": "isosurface", "ambient": 0.3,
                  "isovalues": [{"value": 0.5, "color": [1, 0, 0]}, {"value": 0.8, "color": [0, 1, 0]}],
                  "lights": [{"direction": [0, 3, 4], "diffuse": 0.5}]}})",
                                 "i.json");
    EXPECT_EQ(iso.optics.model, OpticalModel::Isosurface);
    ASSERT_EQ(iso.optics.isovalues.size(), 2u);
    EXPECT_EQ(iso.optics.isovalues[1].value, 0.8);
    EXPECT_EQ(iso.optics.isoAmbient, 0.3);
    ASSERT_EQ(iso.optics.lights.size(), 1u);
    EXPECT_DOUBLE_EQ(iso.optics.lights[0].direction.y, 0.6);
    const Scene mip = parseScene(R"({"mesh": {"generate": "grid"}, "transfer_function":
        {"preset": "hot"}, "model": {"type": "mip", "unit_length": 0.25}})",
                                 "m.json");
    EXPECT_EQ(mip.optics.model, OpticalModel::Mip);
    EXPECT_EQ(mip.optics.mipUnitLength, 0.25);
}

TEST(Scene, FitFramesTheBounds) {
    const Scene s = parseScene(R"({"mesh": {"generate": "grid", "n": 3},
        "transfer_function": {"preset": "hot"},
        "camera": {"fit": true, "azimuth_deg": 0, "elevation_deg": 0, "fov_y_deg": 30},
        "image": {"width": 100, "height": 100}})",
                               "f.json");
    const TetMesh m = loadSceneMesh(s);
    const Camera c = sceneCamera(s, m);
    const double r = std::sqrt(3.0);
    const double d = r / std::sin(15.0 * std::numbers::pi / 180.0);
    EXPECT_NEAR(c.eye.x, 0.0, 1e-12);
    EXPECT_NEAR(c.eye.y, 0.0, 1e-12);
    EXPECT_NEAR(c.eye.z, d, 1e-12);
    EXPECT_EQ(c.target, glm::dvec3(0.0));
    EXPECT_LT(c.zNear, d - r);
    EXPECT_GT(c.zFar, d + r);
    c.validate();
    // Every bbox corner projects inside the view, for several angles and aspects.
    for (double az : {0.0, 37.0, 135.0, -80.0})
        for (double el : {-60.0, 0.0, 45.0})
            for (bool ortho : {false, true})
                for (int w : {100, 300, 40})
                    for (const glm::dvec3 up : {glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)}) {
                        Scene t = s;
                        t.camera.camera.up = up;
                        t.camera.azimuthDeg = az;
                        t.camera.elevationDeg = el;
                        t.camera.camera.width = w;
                        t.camera.camera.projection =
                            ortho ? Projection::Orthographic : Projection::Perspective;
                        const Camera k = sceneCamera(t, m);
                        k.validate();
                        const glm::dmat4 vp = k.viewProjection();
                        for (int corner = 0; corner < 8; ++corner) {
                            const glm::dvec4 p(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1,
                                               corner & 4 ? 1 : -1, 1);
                            const glm::dvec4 q = vp * p;
                            for (int a = 0; a < 3; ++a)
                                EXPECT_LE(std::abs(q[a] / q.w), 1.0 + 1e-9)
                                    << "az " << az << " el " << el << " ortho " << ortho << " w "
                                    << w;
                        }
                    }
    // Azimuth 90 looks from +x; with up = +z, azimuth 0 looks from +x and elevation along z.
    Scene t = s;
    t.camera.azimuthDeg = 90;
    EXPECT_NEAR(sceneCamera(t, m).eye.x, d, 1e-12);
    t.camera.azimuthDeg = 0;
    t.camera.elevationDeg = 30;
    t.camera.camera.up = {0, 0, 1};
    const Camera zc = sceneCamera(t, m);
    EXPECT_NEAR(zc.eye.x, d * std::cos(std::numbers::pi / 6), 1e-12);
    EXPECT_NEAR(zc.eye.y, 0.0, 1e-12);
    EXPECT_NEAR(zc.eye.z, d * 0.5, 1e-12);
}

TEST(Scene, NoCameraBlockMeansFit) {
    const Scene s = parseScene(
        R"({"mesh": {"generate": "grid"}, "transfer_function": {"preset": "hot"}})", "d.json");
    EXPECT_TRUE(s.camera.fit);
    EXPECT_EQ(s.optics.model, OpticalModel::EmissionAbsorption);
    EXPECT_EQ(s.camera.camera.width, 512);
}

TEST(Scene, SceneErrorLocatesVariantKeys) {
    const Scene s = parseScene(
        "{\"mesh\": {\"generate\": \"grid\"},\n"
        "\"transfer_function\": {\"preset\": \"hot\"},\n"
        "\"variant\": {\n  \"lut\": \"hilo17\",\n  \"list\": [1, 2]}}",
        "v.json");
    EXPECT_EQ(std::string(sceneError(s, "/variant/lut", "bad value").what()),
              "v.json:4: key 'variant.lut': bad value");
    EXPECT_EQ(std::string(sceneError(s, "/variant/list/1", "x").what()),
              "v.json:5: key 'variant.list[1]': x");
}

TEST(Scene, GeneratedShapesThroughTheScene) {
    const Scene s = parseScene(R"({"mesh": {"generate": "two_gears", "teeth": 8, "layers": 3,
        "tetgen": "pq1.4", "field": "sphere"}, "transfer_function": {"preset": "hot"}})",
                               "g.json");
    const TetMesh m = loadSceneMesh(s);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 2u);
    EXPECT_FALSE(topo.convex);
    EXPECT_EQ(m.fields[static_cast<size_t>(m.activeField)].name, "scalar");
    // A TetGen error is located at the scene's tetgen key.
    const Scene bad = parseScene(
        "{\"mesh\": {\"generate\": \"torus\",\n\"tetgen\": \"pqV\"},"
        "\"transfer_function\": {\"preset\": \"hot\"}}",
        "b.json");
    try {
        loadSceneMesh(bad);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("b.json:2: key 'mesh.tetgen':"), std::string::npos)
            << e.what();
    }
}

TEST(Scene, LoadMeshObjectWithoutAFile) {
    const nlohmann::json obj = {{"generate", "grid"}, {"n", {3, 3, 2}}, {"field", "constant"}};
    const TetMesh m = loadMeshObject(obj, ".", "cli");
    EXPECT_EQ(m.vertexCount(), 18u);
    try {
        loadMeshObject({{"generate", "grid"}, {"n", 1}}, ".", "cli");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "cli: key 'n': expected an integer in [2, 4096], got 1");
    }
}

TEST(Scene, ShippedScenesLoad) {
    const fs::path dir = test::sourceDir() / "scenes";
    ASSERT_TRUE(fs::exists(dir / "demo.json"));
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".json") continue;
        SCOPED_TRACE(e.path().string());
        // Experiment files (a top-level "scenes" list) live here too: they must load, with
        // every scene they name (docs/experiment-format.md).
        std::ifstream in(e.path());
        if (nlohmann::json::parse(in).contains("scenes")) {
            EXPECT_FALSE(loadExperiment(e.path()).scenes.empty());
            continue;
        }
        const Scene s = loadScene(e.path());
        ++n;
        // Every mesh loads: the data sets the scenes name ship in data/.
        if (e.path().filename() == "ironprot.json") continue;  // 1.5 M tets: too slow here
        const TetMesh m = loadSceneMesh(s);
        EXPECT_GT(m.tetCount(), 0u);
        sceneCamera(s, m).validate();
    }
    EXPECT_GE(n, 4);
}

TEST(Scene, RealDataScenesMatchThePapers) {
    const Scene s = loadScene(test::sourceDir() / "scenes" / "bluntfin.json");
    // The shipped scene names its data "data:bluntfin/...", resolved under the data root.
    EXPECT_EQ(
        s.mesh["plot3d"]["xyz"].get<std::string>(),
        fs::absolute(test::dataDir() / "bluntfin" / "bluntfinxyz.bin").lexically_normal().string());
    tetra::LoadReport rep;
    const TetMesh m = loadSceneMesh(s, &rep);
    EXPECT_EQ(rep.tetsRead, 187395u);
    EXPECT_EQ(m.tetCount() + rep.degenerateTetsRemoved, 187395u);
    const auto sc = m.scalar();
    EXPECT_NEAR(*std::min_element(sc.begin(), sc.end()), 0.1926, 1e-4);
    EXPECT_NEAR(*std::max_element(sc.begin(), sc.end()), 4.9775, 1e-4);
}

}  // namespace
}  // namespace tetrast::scene
