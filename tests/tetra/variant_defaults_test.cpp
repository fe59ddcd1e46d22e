// Each method starts from its own documented defaults; the era checks refuse what the profile's
// GPU cannot run; the registry offers only knob values that run; `auto` tables are float on
// a profile that filters textures exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include "core/error.h"
#include "reference/metrics.h"
#include "reference/renderer.h"
#include "tetra/knobs.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/structured.h"
#include "tetra/render.h"
#include "tetra/slicing/volume.h"
#include "tetra/variant.h"

namespace tetrast::tetra {
namespace {

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(VariantDefaults, EveryMethodStartsFromItsOwnDefaults) {
    for (const MethodInfo& m : listVariants()) {
        SCOPED_TRACE(m.algorithm + "/" + m.method);
        // Only the method given (the scene form {"method": ...}); also from another method.
        for (const Variant& v :
             {Variant::fromJson({{"algorithm", m.algorithm}, {"method", m.method}}), [&] {
                  Variant w;  // pt/preint
                  w.set("algorithm", m.algorithm);
                  w.set("method", m.method);
                  return w;
              }()}) {
            const nlohmann::json j = v.toJson();
            EXPECT_EQ(j.size(), m.knobs.size() + 2);
            for (const VariantKnobInfo& k : m.knobs)
                EXPECT_EQ(j.at(k.name), k.defaultValue) << k.name;
        }
    }
    // pt/kraus's documented table: auto (hilo16 off the exact profile) on a log axis.
    const Variant kraus = Variant::fromJson({{"method", "kraus"}});
    EXPECT_EQ(kraus.get("lut"), "auto");
    EXPECT_EQ(kraus.get("lut_scale"), "log");
    const KrausKnobs k = KrausKnobs::from(kraus, pipeline::Profile::nv40());
    EXPECT_EQ(k.lut.storage, TableStorage::Hilo16);
    EXPECT_EQ(k.lut.axis, LengthAxis::Log);
    // Knobs set explicitly survive a method switch; defaults of the old method do not.
    Variant v = Variant::fromJson({{"lut", "float"}, {"sort", "mpvonc"}});
    v.set("method", "kraus");
    EXPECT_EQ(v.get("lut"), "float");
    EXPECT_EQ(v.get("sort"), "mpvonc");
    EXPECT_EQ(v.get("lut_scale"), "log");
}

struct Scene {
    TetMesh mesh;
    MeshTopology topo;
    Camera camera;
    TransferFunction tf{
        {{0.0, 0.9, 0.3, 0.1, 0.5}, {0.5, 0.2, 0.8, 0.3, 2.0}, {1.0, 0.1, 0.2, 0.9, 1.0}}};
};

Scene grid(bool perspective) {
    Scene s;
    s.mesh = makeGrid({4, 4, 4}, {-1, -1, -1}, {1, 1, 1}, 5);
    AnalyticField f;
    f.kind = AnalyticField::Kind::Sphere;
    applyField(s.mesh, f, "r");
    s.topo = buildTopology(s.mesh);
    s.camera.projection = perspective ? Projection::Perspective : Projection::Orthographic;
    s.camera.eye = {2.5, 1.8, 3.5};
    s.camera.target = {0, 0, 0};
    s.camera.fovYDeg = 40;
    s.camera.orthoHeight = 3.6;
    s.camera.width = s.camera.height = 24;
    return s;
}

Image renderWith(const Scene& s, const nlohmann::json& variant, const char* profile,
                 OpticalModel model = OpticalModel::EmissionAbsorption) {
    RenderRequest rq;
    rq.optics.model = model;
    rq.mesh = &s.mesh;
    rq.topo = &s.topo;
    rq.camera = s.camera;
    rq.tf = s.tf;
    rq.variant = Variant::fromJson(variant);
    rq.profile = pipeline::Profile::preset(profile);
    std::optional<slicing::Volume> vol;  // slicing: the grid is the volume, one block per cell
    std::optional<slicing::Carrier> carrier;
    if (rq.variant.algorithm() == "slicing") {
        vol = slicing::volumeFromGridMesh(s.mesh, "grid");
        carrier = slicing::makeCarrier(*vol, 1, 5, {});
        rq.volume = &*vol;
        rq.carrier = &*carrier;
    }
    return render(rq);
}

bool samePixels(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height()) return false;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < 4; ++c)
                if (a.pixel(x, y)[c] != b.pixel(x, y)[c]) return false;
    return true;
}

TEST(VariantDefaults, KrausRendersWithItsDocumentedTable) {
    const Scene s = grid(true);
    const Image def = renderWith(s, {{"method", "kraus"}}, "nv40");
    EXPECT_TRUE(samePixels(
        def,
        renderWith(s, {{"method", "kraus"}, {"lut", "hilo16"}, {"lut_scale", "log"}}, "nv40")));
    EXPECT_FALSE(samePixels(
        def,
        renderWith(s, {{"method", "kraus"}, {"lut", "rgba8"}, {"lut_scale", "uniform"}}, "nv40")));
    // dither=alpha randomises the 8-bit rounding: not a no-op on the default table.
    EXPECT_FALSE(
        samePixels(def, renderWith(s, {{"method", "kraus"}, {"dither", "alpha"}}, "nv40")));
}

TEST(VariantDefaults, FragmentProgramMethodsRefuseGf3WithTheSameError) {
    const Scene s = grid(false);
    const std::string kraus = errorOf([&] { renderWith(s, {{"method", "kraus"}}, "gf3"); });
    const std::string vicp = errorOf([&] {
        renderWith(s, {{"algorithm", "vicp"}, {"method", "fragment"}}, "gf3");
    });
    EXPECT_NE(kraus.find("pt/kraus needs ARB_fragment_program"), std::string::npos) << kraus;
    EXPECT_NE(kraus.find("fp.available=false"), std::string::npos) << kraus;
    std::string expected = kraus;
    expected.replace(expected.find("pt/kraus"), 8, "vicp/fragment");
    EXPECT_EQ(vicp, expected);
    EXPECT_THROW(renderWith(s, {{"method", "kraus"}}, "gf3"), InputError);
}

// Every value the registry offers for every knob runs on at least one profile, changed from
// the method's defaults alone or with what it documents needing: an unsorted vicp draw
// renders emission, an incremental table build a uniform length axis (the camera is
// orthographic for vicp/gf3).
TEST(VariantDefaults, EveryOfferedKnobValueRuns) {
    const Scene ortho = grid(false);
    int renders = 0;
    for (const MethodInfo& m : listVariants()) {
        for (const VariantKnobInfo& k : m.knobs) {
            std::vector<std::string> values = k.values;
            if (values.empty()) values = {k.defaultValue};
            for (const std::string& value : values) {
                SCOPED_TRACE(m.algorithm + "/" + m.method + " " + k.name + "=" + value);
                nlohmann::json var = {
                    {"algorithm", m.algorithm}, {"method", m.method}, {k.name, value}};
                OpticalModel model = OpticalModel::EmissionAbsorption;
                if (k.name == "sort" && value == "none" && m.algorithm == "vicp")
                    model = OpticalModel::Emission;
                if (k.name == "lut_build" && value == "incremental") var["lut_scale"] = "uniform";
                std::string errors;
                bool ran = false;
                for (const char* profile : {"gf3", "nv40", "exact"}) {
                    const std::string e = errorOf([&] { renderWith(ortho, var, profile, model); });
                    ++renders;
                    if (e.empty()) {
                        ran = true;
                        break;
                    }
                    errors += std::string(profile) + ": " + e + "\n";
                }
                EXPECT_TRUE(ran) << errors;
            }
        }
    }
    EXPECT_GT(renders, 60);
    // What pt/preint cannot draw is not offered.
    const MethodInfo& preint =
        *std::find_if(listVariants().begin(), listVariants().end(),
                      [](const MethodInfo& m) { return m.method == "preint"; });
    for (const VariantKnobInfo& k : preint.knobs) {
        if (k.name == "lut") {
            EXPECT_EQ(k.values, (std::vector<std::string>{"auto", "rgba8", "float"}));
        }
        if (k.name == "lut_scale") {
            EXPECT_EQ(k.values, (std::vector<std::string>{"uniform"}));
        }
    }
}

// `auto` tables are float on the exact profile: the default variant there renders as
// lut=float does. For pt/preint the table's format is the main error (4x smaller RMSE than
// RGBA8 against the reference); pt/kraus's log axis of 16 texels dominates its error here, so
// the float table only has to be no worse.
TEST(VariantDefaults, AutoTablesAreFloatOnExact) {
    const Scene s = grid(false);
    reference::RenderOptions opt;
    reference::Renderer ref(s.mesh, s.tf, OpticalParams{}, opt);
    const Image truth = ref.render(s.camera, {0, 0, 0, 0}).image;
    for (const char* method : {"preint", "kraus"}) {
        SCOPED_TRACE(method);
        const Image def = renderWith(s, {{"method", method}}, "exact");
        EXPECT_TRUE(
            samePixels(def, renderWith(s, {{"method", method}, {"lut", "float"}}, "exact")));
        const Image eight = renderWith(s, {{"method", method}, {"lut", "rgba8"}}, "exact");
        const double eDef = reference::compareImages(def, truth).rmse;
        const double e8 = reference::compareImages(eight, truth).rmse;
        std::printf("%s exact: rmse auto %.3g, rgba8 %.3g\n", method, eDef, e8);
        EXPECT_LT(eDef, std::string(method) == "preint" ? e8 / 4 : e8);
    }
    EXPECT_TRUE(LutKnobs::exactTextures(pipeline::Profile::exact()));
    for (const pipeline::Profile& p :
         {pipeline::Profile::gf3(), pipeline::Profile::nv3x(), pipeline::Profile::nv40()})
        EXPECT_FALSE(LutKnobs::exactTextures(p)) << p.name;
}

}  // namespace
}  // namespace tetrast::tetra
