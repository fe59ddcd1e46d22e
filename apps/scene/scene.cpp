// Scene-file loader: strict JSON with positions (json_lines.h), then a validating walk
// over the schema of docs/scene-format.md. Every error is "FILE:LINE: key 'a.b': ...".
#include "apps/scene/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "apps/scene/json_lines.h"
#include "apps/scene/validate.h"
#include "core/limits.h"
#include "raster/rasterizer.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/generators.h"
#include "tetra/mesh/surface_io.h"

namespace tetrast::scene {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Fields of view the camera's binary32 projection resolves (a tangent of a few 1e-4 at the
// narrow end, about 115 at the wide end).
constexpr double kMinFovDeg = 0.01, kMaxFovDeg = 179.0;

using namespace detail;  // Ctx, Val, Obj (validate.h)

// ---------------------------------------------------------------------------------------
// Mesh object

struct MeshSpec {
    enum class Source { File, Plot3d, Raw, Generate, Surface } source = Source::File;
    std::string file, xyz, q, function = "density";
    tetra::RawVolume raw;
    std::string kind;  // generate
    tetra::GridDims n{16, 16, 16};
    glm::dvec3 lo{-1.0}, hi{1.0};
    tetra::TorusParams torus;
    tetra::HollowSphereParams hollow;
    tetra::TwoGearsParams gears;  // gears.gear for the single gear
    tetra::HoledGridParams holed;
    std::string tetgen = tetra::kDefaultTetgenSwitches;
    std::string tetgenPtr, tetgenKey, meshPtr, meshKey;
    std::optional<tetra::AnalyticField> field;
    std::string scalar;
    tetra::LoadOptions opt;
};

const std::vector<std::string> kGenerateKinds = {"grid", "torus",     "hollow_sphere",
                                                 "gear", "two_gears", "holed_grid"};

tetra::AnalyticField parseField(const Val& v) {
    tetra::AnalyticField f;
    if (v.isString()) {
        try {
            f.kind = tetra::AnalyticField::parseKind(v.str());
        } catch (const InputError& e) {
            v.fail(e.message());
        }
        if (f.kind == tetra::AnalyticField::Kind::Gaussians)
            f.gaussians = {{glm::dvec3(0.0), 0.25, 1.0}};
        return f;
    }
    Obj o = v.object();
    const Val t = o.req("type");
    try {
        f.kind = tetra::AnalyticField::parseKind(t.str());
    } catch (const InputError& e) {
        t.fail(e.message());
    }
    using K = tetra::AnalyticField::Kind;
    switch (f.kind) {
        case K::Constant:
            if (auto x = o.get("value")) f.value = x->number();
            break;
        case K::Linear:
            if (auto x = o.get("gradient")) f.gradient = x->vec3();
            if (auto x = o.get("offset")) f.offset = x->number();
            break;
        case K::Sphere:
            if (auto x = o.get("center")) f.center = x->vec3();
            break;
        case K::Gaussians: {
            if (auto x = o.get("gaussians")) {
                const size_t n = x->arraySize(1, 1024, "an array of 1 to 1024 gaussian objects");
                for (size_t i = 0; i < n; ++i) {
                    Obj g = x->at(i).object();
                    tetra::Gaussian ga;
                    ga.center = g.req("center").vec3();
                    if (auto s = g.get("sigma")) ga.sigma = s->positive();
                    if (auto a = g.get("amplitude")) ga.amplitude = a->number();
                    g.finish();
                    f.gaussians.push_back(ga);
                }
            } else {
                f.gaussians = {{glm::dvec3(0.0), 0.25, 1.0}};
            }
            break;
        }
        case K::Orbital:
            if (auto x = o.get("center")) f.center = x->vec3();
            if (auto x = o.get("scale")) f.orbitalScale = x->positive();
            break;
    }
    o.notApplicable({"value", "gradient", "offset", "center", "gaussians", "scale"},
                    "field type '" + t.str() + "'");
    o.finish();
    return f;
}

void parseGear(Obj& o, tetra::GearParams& g) {
    if (auto x = o.get("teeth")) g.teeth = x->integer32(3, 512);
    if (auto x = o.get("outer_radius")) g.outerRadius = x->positive();
    if (auto x = o.get("root_radius")) g.rootRadius = x->positive();
    if (auto x = o.get("thickness")) g.thickness = x->positive();
    if (auto x = o.get("twist_deg")) g.twistDeg = x->numberIn(-360.0, 360.0);
    if (auto x = o.get("layers")) g.layers = x->integer32(1, 1000);
    if (!(g.rootRadius < g.outerRadius))
        o.val().fail(fmt::format("root_radius ({}) must be below outer_radius ({})", g.rootRadius,
                                 g.outerRadius));
}

// Which of the shared mesh keys a source takes, and how "does not apply to ..." messages
// name it.
struct SourceKeys {
    std::string context;
    bool split = false, tetgen = false, field = false, scalar = true;
};

SourceKeys parseFileSource(Obj& o, const fs::path& baseDir, MeshSpec& m) {
    m.source = MeshSpec::Source::File;
    m.file = o.child("file").path(baseDir);
    if (tetra::isSurfaceFile(m.file))
        o.failKey("file", "'" + m.file +
                              "' is a surface; use \"surface\" to tetrahedralize it with "
                              "TetGen");
    SourceKeys k;
    k.split = true;
    k.context = "a mesh file";
    return k;
}

SourceKeys parsePlot3dSource(Obj& o, const fs::path& baseDir, MeshSpec& m) {
    m.source = MeshSpec::Source::Plot3d;
    Obj p = o.child("plot3d").object();
    m.xyz = p.req("xyz").path(baseDir);
    if (auto q = p.get("q")) m.q = q->path(baseDir);
    if (auto f = p.get("function")) m.function = f->nonEmptyStr();
    p.finish();
    SourceKeys k;
    k.split = true;
    k.scalar = false;  // the Q function is the scalar
    k.context = "a plot3d mesh (the scalar is plot3d.function)";
    return k;
}

SourceKeys parseRawSource(Obj& o, const fs::path& baseDir, MeshSpec& m) {
    m.source = MeshSpec::Source::Raw;
    Obj r = o.child("raw").object();
    m.file = r.req("file").path(baseDir);
    const Val d = r.req("dims");
    d.arraySize(3, 3, "an array of 3 integers (points per axis)");
    for (size_t i = 0; i < 3; ++i)
        m.raw.dims[i] = static_cast<uint32_t>(d.at(i).integer(2, 1 << 16));
    const Val t = r.req("type");
    try {
        m.raw.type = tetra::parseRawType(t.str());
    } catch (const InputError& e) {
        t.fail(e.message());
    }
    if (auto s = r.get("spacing")) {
        s->arraySize(3, 3, "an array of 3 numbers > 0");
        for (size_t i = 0; i < 3; ++i) m.raw.spacing[i] = s->at(i).positive();
    }
    if (auto s = r.get("origin")) {
        const glm::dvec3 p = s->vec3();
        m.raw.origin = {p.x, p.y, p.z};
    }
    if (auto b = r.get("big_endian")) m.raw.bigEndian = b->boolean();
    r.finish();
    SourceKeys k;
    k.split = true;
    k.scalar = false;
    k.context = "a raw volume";
    return k;
}

// generate "grid": points per axis ("n") and "bounds".
void parseGridGenerator(Obj& o, MeshSpec& m) {
    if (auto n = o.get("n")) {
        if (n->isNumber()) {
            const auto c = static_cast<uint32_t>(n->integer(2, 4096));
            m.n = {c, c, c};
        } else {
            n->arraySize(3, 3, "an integer or an array of 3 integers (points per axis)");
            m.n = {static_cast<uint32_t>(n->at(0).integer(2, 1 << 16)),
                   static_cast<uint32_t>(n->at(1).integer(2, 1 << 16)),
                   static_cast<uint32_t>(n->at(2).integer(2, 1 << 16))};
        }
        // Tets are indexed by uint32 and points by uint32.
        if (static_cast<double>(m.n.cellCount()) * 6.0 > 4.0e9)
            n->fail(fmt::format("grid of {}x{}x{} points is too large (at most ~4e9 tets)", m.n.ni,
                                m.n.nj, m.n.nk));
    }
    if (auto b = o.get("bounds")) {
        b->arraySize(2, 2, "[[xmin,ymin,zmin],[xmax,ymax,zmax]]");
        m.lo = b->at(0).vec3();
        m.hi = b->at(1).vec3();
        if (!(m.lo.x < m.hi.x && m.lo.y < m.hi.y && m.lo.z < m.hi.z))
            b->fail("expected min < max on every axis");
    }
}

// generate "holed_grid": the grid keys, "hole" (box or cylinder) and "hole_size".
void parseHoledGridGenerator(Obj& o, MeshSpec& m) {
    m.n = m.holed.n;
    parseGridGenerator(o, m);
    if (auto h = o.get("hole")) {
        const std::string kind = h->str();
        if (kind != "box" && kind != "cylinder")
            h->fail(fmt::format("unknown hole '{}' (expected box or cylinder)", kind));
        m.holed.hole = kind == "box" ? tetra::HoledGridParams::Hole::Box
                                     : tetra::HoledGridParams::Hole::Cylinder;
    }
    if (auto x = o.get("hole_size")) m.holed.holeSize = x->numberIn(1e-6, 0.999);
}

// The generators tetrahedralized by TetGen: torus, hollow_sphere, gear, two_gears.
void parseTetgenGenerator(const Val& v, Obj& o, MeshSpec& m) {
    if (m.kind == "torus") {
        if (auto x = o.get("major_radius")) m.torus.majorRadius = x->positive();
        if (auto x = o.get("minor_radius")) m.torus.minorRadius = x->positive();
        if (auto x = o.get("segments")) {
            x->arraySize(2, 2, "[around the axis, around the tube]");
            m.torus.segmentsMajor = x->at(0).integer32(3, 4096);
            m.torus.segmentsMinor = x->at(1).integer32(3, 4096);
        }
        if (!(m.torus.minorRadius < m.torus.majorRadius))
            v.fail(fmt::format("minor_radius ({}) must be below major_radius ({})",
                               m.torus.minorRadius, m.torus.majorRadius));
    } else if (m.kind == "hollow_sphere") {
        if (auto x = o.get("outer_radius")) m.hollow.outerRadius = x->positive();
        if (auto x = o.get("inner_radius")) m.hollow.innerRadius = x->positive();
        if (auto x = o.get("subdivisions")) m.hollow.subdivisions = x->integer32(0, 6);
        if (!(m.hollow.innerRadius < m.hollow.outerRadius))
            v.fail(fmt::format("inner_radius ({}) must be below outer_radius ({})",
                               m.hollow.innerRadius, m.hollow.outerRadius));
    } else if (m.kind == "gear") {
        parseGear(o, m.gears.gear);
    } else {  // two_gears
        parseGear(o, m.gears.gear);
        if (auto x = o.get("gap")) m.gears.gap = x->positive();
    }
}

SourceKeys parseGenerateSource(const Val& v, Obj& o, MeshSpec& m) {
    m.source = MeshSpec::Source::Generate;
    const Val k = o.child("generate");
    m.kind = k.str();
    if (std::find(kGenerateKinds.begin(), kGenerateKinds.end(), m.kind) == kGenerateKinds.end())
        k.fail(fmt::format("unknown generator '{}' (expected one of: {})", m.kind,
                           joinNames(kGenerateKinds)));
    SourceKeys keys;
    keys.context = "generate '" + m.kind + "'";
    keys.field = true;
    if (m.kind == "grid") {
        keys.split = true;
        parseGridGenerator(o, m);
    } else if (m.kind == "holed_grid") {
        keys.split = true;
        parseHoledGridGenerator(o, m);
    } else {
        keys.tetgen = true;
        parseTetgenGenerator(v, o, m);
    }
    return keys;
}

SourceKeys parseSurfaceSource(Obj& o, const fs::path& baseDir, MeshSpec& m) {
    m.source = MeshSpec::Source::Surface;
    m.file = o.child("surface").path(baseDir);
    if (!tetra::isSurfaceFile(m.file))
        o.failKey("surface", "'" + m.file + "' is not a surface file (.off, .ply or .stl)");
    SourceKeys k;
    k.tetgen = true;
    k.field = true;
    k.context = "a surface";
    return k;
}

// The keys every source may share (split, tetgen, field, scalar: where the source takes
// them), strict and merge_tolerance; the keys of other sources are reported as not applying.
void parseSharedMeshKeys(Obj& o, const SourceKeys& keys, MeshSpec& m) {
    if (keys.split)
        if (auto s = o.get("split")) {
            const int64_t sp = s->integer(5, 6);
            m.opt.split = static_cast<int>(sp);
        }
    if (keys.tetgen)
        if (auto t = o.get("tetgen")) {
            m.tetgen = t->str();
            m.tetgenPtr = t->ptr();
            m.tetgenKey = t->key();
        }
    if (keys.field)
        if (auto f = o.get("field")) m.field = parseField(*f);
    if (keys.scalar)
        if (auto s = o.get("scalar")) m.scalar = s->nonEmptyStr();
    if (auto s = o.get("strict")) m.opt.strict = s->boolean();
    if (auto t = o.get("merge_tolerance")) m.opt.mergeTolerance = t->numberIn(0.0, 1.0);
    o.notApplicable({"split",        "tetgen",       "field",        "scalar",      "n",
                     "bounds",       "major_radius", "minor_radius", "segments",    "outer_radius",
                     "inner_radius", "subdivisions", "teeth",        "root_radius", "thickness",
                     "twist_deg",    "layers",       "gap",          "hole",        "hole_size"},
                    keys.context);
}

// Exactly one source (file, plot3d, raw, generate, surface) → its own keys → the shared keys.
MeshSpec parseMeshSpec(const Val& v, const fs::path& baseDir) {
    MeshSpec m;
    Obj o = v.object();
    m.meshPtr = v.ptr();
    m.meshKey = v.key();
    const char* sources[] = {"file", "plot3d", "raw", "generate", "surface"};
    std::vector<std::string> present;
    for (const char* s : sources)
        if (o.has(s)) present.push_back(s);
    if (present.empty())
        v.fail("needs exactly one mesh source: file, plot3d, raw, generate or surface");
    if (present.size() > 1)
        o.failKey(present[1],
                  fmt::format("conflicts with '{}' (a mesh has exactly one source)", present[0]));
    const std::string src = present[0];
    const SourceKeys keys = src == "file"       ? parseFileSource(o, baseDir, m)
                            : src == "plot3d"   ? parsePlot3dSource(o, baseDir, m)
                            : src == "raw"      ? parseRawSource(o, baseDir, m)
                            : src == "generate" ? parseGenerateSource(v, o, m)
                                                : parseSurfaceSource(o, baseDir, m);
    parseSharedMeshKeys(o, keys, m);
    o.finish();
    if (m.source == MeshSpec::Source::File) m.opt.field = m.scalar;
    if (m.source == MeshSpec::Source::Plot3d) m.opt.field = m.function;
    return m;
}

TetMesh buildMesh(const MeshSpec& m, const Ctx& ctx, tetra::LoadReport* report, bool strict) {
    tetra::LoadReport local;
    tetra::LoadReport& rep = report ? *report : local;
    rep = {};
    tetra::LoadOptions opt = m.opt;
    opt.strict = opt.strict || strict;
    const std::string fieldName = m.scalar.empty() ? "scalar" : m.scalar;
    auto withField = [&](TetMesh mesh) {
        const tetra::AnalyticField f = m.field.value_or(tetra::AnalyticField{});
        tetra::applyField(mesh, f, fieldName);
        return mesh;
    };
    // TetGen problems are located at the scene's "tetgen" key (or the mesh object).
    auto tet = [&](const tetra::SurfaceMesh& s, const std::string& what) {
        try {
            return withField(tetra::tetrahedralize(s, m.tetgen, what, opt, &rep));
        } catch (const InputError& e) {
            const std::string ptr = m.tetgenPtr.empty() ? m.meshPtr : m.tetgenPtr;
            ctx.fail(ptr, m.tetgenPtr.empty() ? m.meshKey : m.tetgenKey, e.what());
        }
    };
    switch (m.source) {
        case MeshSpec::Source::File:
            return tetra::readMesh(m.file, opt, &rep);
        case MeshSpec::Source::Plot3d:
            return tetra::readPlot3d(m.xyz, m.q, m.function, opt, &rep);
        case MeshSpec::Source::Raw:
            return tetra::readRaw(m.file, m.raw, opt, &rep);
        case MeshSpec::Source::Surface:
            return tet(tetra::readSurface(m.file), m.file);
        case MeshSpec::Source::Generate:
            break;
    }
    if (m.kind == "grid")
        return tetra::generateGrid(m.n, m.lo, m.hi, opt.split,
                                   m.field.value_or(tetra::AnalyticField{}), fieldName, &rep);
    if (m.kind == "holed_grid") {
        tetra::HoledGridParams hp = m.holed;
        hp.n = m.n;
        hp.lo = m.lo;
        hp.hi = m.hi;
        hp.split = opt.split;
        try {
            return tetra::generateHoledGrid(hp, m.field.value_or(tetra::AnalyticField{}), fieldName,
                                            &rep);
        } catch (const InputError& e) {
            ctx.fail(m.meshPtr, m.meshKey, e.what());
        }
    }
    // Shape errors are located by the caller's key; the message names the generator.
    if (m.kind == "torus") return tet(tetra::makeTorusSurface(m.torus), "torus");
    if (m.kind == "hollow_sphere")
        return tet(tetra::makeHollowSphereSurface(m.hollow), "hollow_sphere");
    if (m.kind == "gear") return tet(tetra::makeGearSurface(m.gears.gear), "gear");
    return tet(tetra::makeTwoGearsSurface(m.gears), "two_gears");
}

// ---------------------------------------------------------------------------------------
// Transfer function, model, camera, image

struct PresetDef {
    const char* name;
    std::vector<TfPoint> points;  // over [0, 1]
};

const std::vector<PresetDef>& presets() {
    static const std::vector<PresetDef> p = {
        {"grey_ramp", {{0.0, 0, 0, 0, 0}, {1.0, 1, 1, 1, 1}}},
        {"hot",
         {{0.0, 0, 0, 0, 0},
          {1.0 / 3.0, 1, 0, 0, 1.0 / 3.0},
          {2.0 / 3.0, 1, 1, 0, 2.0 / 3.0},
          {1.0, 1, 1, 1, 1}}},
        {"cool_warm",
         {{0.0, 0.23, 0.30, 0.75, 0.5}, {0.5, 0.87, 0.87, 0.87, 0.1}, {1.0, 0.71, 0.02, 0.15, 1}}},
        {"spike",
         {{0.0, 0, 0, 0, 0},
          {0.45, 0, 0, 0, 0},
          {0.5, 1, 0.8, 0.2, 1},
          {0.55, 0, 0, 0, 0},
          {1.0, 0, 0, 0, 0}}},
    };
    return p;
}

TransferFunction parseTf(const Val& v) {
    Obj o = v.object();
    double tauScale = 1.0;
    if (auto t = o.get("tau_scale")) tauScale = t->nonNegative();
    const bool hasPoints = o.has("points"), hasPreset = o.has("preset");
    if (hasPoints == hasPreset)
        v.fail(hasPoints ? "give either 'points' or 'preset', not both"
                         : "needs 'points' ([[s,r,g,b,tau], ...]) or 'preset' (" +
                               joinNames(tfPresetNames()) + ")");
    if (hasPoints) {
        const Val p = o.child("points");
        const size_t n = p.arraySize(1, 65536, "an array of [s, r, g, b, tau] points");
        std::vector<TfPoint> pts;
        for (size_t i = 0; i < n; ++i) {
            const Val e = p.at(i);
            const auto q = e.numbers(5);
            if (q[1] < 0 || q[2] < 0 || q[3] < 0) e.fail("colour components must be >= 0");
            if (q[4] < 0) e.fail(fmt::format("tau must be >= 0, got {}", q[4]));
            if (i > 0 && q[0] < pts.back().s)
                e.fail(
                    fmt::format("s = {} is below the previous point's s = {} (points must be "
                                "sorted by s)",
                                q[0], pts.back().s));
            if (q[4] * tauScale > Val::kMaxSceneMagnitude)
                e.fail(
                    fmt::format("tau {} x tau_scale {} is above {:g}, expected a smaller "
                                "extinction",
                                q[4], tauScale, Val::kMaxSceneMagnitude));
            pts.push_back({q[0], q[1], q[2], q[3], q[4] * tauScale});
        }
        o.notApplicable({"range"}, "explicit points");
        o.finish();
        try {
            return TransferFunction(std::move(pts));
        } catch (const InputError& e) {
            p.fail(e.message());
        }
    }
    const Val pr = o.child("preset");
    const std::string name = pr.str();
    double lo = 0.0, hi = 1.0;
    if (auto r = o.get("range")) {
        const auto q = r->numbers(2);
        lo = q[0];
        hi = q[1];
        if (!(lo < hi)) r->fail("expected [lo, hi] with lo < hi");
    }
    o.finish();
    TransferFunction tf;
    try {
        tf = tfPreset(name, lo, hi, tauScale);
    } catch (const InputError& e) {
        pr.fail(e.message());
    }
    for (const TfPoint& p : tf.points())
        if (p.tau > Val::kMaxSceneMagnitude)
            o.failKey("tau_scale", fmt::format("makes the preset's tau {:g}, above {:g}; expected "
                                               "a smaller scale",
                                               p.tau, Val::kMaxSceneMagnitude));
    return tf;
}

DepthCue parseDepthCue(const Val& v) {
    Obj o = v.object();
    DepthCue d;
    d.nearDepth = o.req("near").number();
    d.farDepth = o.req("far").number();
    if (auto f = o.get("far_factor")) d.farFactor = f->nonNegative();
    if (!(d.farDepth > d.nearDepth)) o.failKey("far", "must be greater than near");
    o.finish();
    return d;
}

void parseModel(const Val& v, OpticalParams& op, bool& hasIsovalues) {
    if (v.isString()) {
        try {
            op.model = parseOpticalModel(v.str());
        } catch (const InputError& e) {
            v.fail(e.message());
        }
        if (op.model == OpticalModel::Isosurface)
            v.fail(
                "model 'isosurface' needs isovalues: use {\"type\": \"isosurface\", "
                "\"isovalues\": [...]}");
        return;
    }
    Obj o = v.object();
    const Val t = o.req("type");
    try {
        op.model = parseOpticalModel(t.str());
    } catch (const InputError& e) {
        t.fail(e.message());
    }
    const std::string ctx = "model '" + t.str() + "'";
    if (op.model == OpticalModel::Mip)
        if (auto u = o.get("unit_length")) op.mipUnitLength = u->positive();
    if (op.model == OpticalModel::Isosurface) {
        const Val iv = o.req("isovalues");
        const size_t n = iv.arraySize(1, 64, "an array of 1 to 64 {value, color} objects");
        for (size_t i = 0; i < n; ++i) {
            Obj e = iv.at(i).object();
            Isovalue x{};
            x.value = e.req("value").number();
            const Val c = e.req("color");
            const auto rgb = c.numbers(3);
            for (double comp : rgb)
                if (comp < 0.0 || comp > 1.0) c.fail("colour components must be in [0, 1]");
            x.color = {rgb[0], rgb[1], rgb[2]};
            e.finish();
            op.isovalues.push_back(x);
        }
        hasIsovalues = true;
        if (auto a = o.get("ambient")) op.isoAmbient = a->nonNegative();
        if (auto l = o.get("lights")) {
            const size_t nl = l->arraySize(0, 8, "an array of up to 8 {direction, diffuse}");
            for (size_t i = 0; i < nl; ++i) {
                Obj e = l->at(i).object();
                DirectionalLight dl;
                dl.direction = e.req("direction").direction();
                if (auto d = e.get("diffuse")) dl.diffuse = d->nonNegative();
                e.finish();
                op.lights.push_back(dl);
            }
        } else {
            op.lights = {DirectionalLight{}};
        }
    }
    if (op.model == OpticalModel::EmissionAbsorption)
        if (auto l = o.get("lighting")) {
            Obj e = l->object();
            VolumeLighting vl;
            if (auto x = e.get("ambient")) vl.ambient = x->nonNegative();
            if (auto x = e.get("diffuse")) vl.diffuse = x->nonNegative();
            if (auto x = e.get("specular")) vl.specular = x->nonNegative();
            if (auto x = e.get("shininess")) vl.shininess = x->positive();
            if (auto x = e.get("direction")) vl.lightDir = x->direction();
            e.finish();
            op.lighting = vl;
        }
    if (auto d = o.get("depth_cue")) op.depthCue = parseDepthCue(*d);
    o.notApplicable({"unit_length", "isovalues", "ambient", "lights", "lighting"}, ctx);
    o.finish();
}

void parseCamera(const Val& v, CameraSpec& cs) {
    Obj o = v.object();
    Camera& c = cs.camera;
    if (auto p = o.get("projection")) {
        const std::string s = p->str();
        if (s == "perspective")
            c.projection = Projection::Perspective;
        else if (s == "orthographic")
            c.projection = Projection::Orthographic;
        else
            p->fail("expected \"perspective\" or \"orthographic\", got \"" + s + "\"");
    }
    if (auto f = o.get("fit")) cs.fit = f->boolean();
    const bool persp = c.projection == Projection::Perspective;
    if (persp) {
        if (auto f = o.get("fov_y_deg")) {
            c.fovYDeg = f->number();
            if (!(c.fovYDeg >= kMinFovDeg && c.fovYDeg <= kMaxFovDeg))
                f->fail(fmt::format("expected a field of view in [{}, {}] degrees, got {}",
                                    kMinFovDeg, kMaxFovDeg, c.fovYDeg));
        }
    } else if (!cs.fit) {
        c.orthoHeight = o.req("height").positive();
    }
    if (auto u = o.get("up")) c.up = u->direction();
    const bool hasNear = o.has("near"), hasFar = o.has("far");
    if (hasNear) c.zNear = o.child("near").positive();
    if (hasFar) c.zFar = o.child("far").positive();
    if (hasNear != hasFar && cs.fit)
        o.failKey(hasNear ? "near" : "far", "with fit, give both near and far or neither");
    if ((hasNear || hasFar) && !(c.zFar > c.zNear))
        o.failKey(hasFar ? "far" : "near",
                  fmt::format("need 0 < near < far, got near {} and far {}", c.zNear, c.zFar));
    cs.nearFarGiven = hasNear && hasFar;
    if (cs.fit) {
        if (auto a = o.get("azimuth_deg")) cs.azimuthDeg = a->numberIn(-360.0, 360.0);
        if (auto e = o.get("elevation_deg")) {
            cs.elevationDeg = e->number();
            if (!(cs.elevationDeg > -90.0 && cs.elevationDeg < 90.0))
                e->fail(fmt::format("expected an elevation in (-90, 90) degrees, got {}",
                                    cs.elevationDeg));
        }
        if (auto m = o.get("margin")) cs.margin = m->positive();
    } else {
        c.eye = o.req("eye").vec3();
        c.target = o.req("target").vec3();
    }
    o.notApplicable({"fov_y_deg"}, "an orthographic camera (it takes 'height')");
    o.notApplicable({"height"}, persp ? "a perspective camera (it takes 'fov_y_deg')"
                                      : "a fitted camera (fit computes the height)");
    o.notApplicable({"eye", "target"}, "a fitted camera (fit places the eye)");
    o.notApplicable({"azimuth_deg", "elevation_deg", "margin"}, "a camera without \"fit\": true");
    o.finish();
    if (!cs.fit) {
        try {
            c.validate("camera");
        } catch (const InputError& e) {
            v.fail(e.message());
        }
    }
}

Scene parseDoc(const JsonDoc& doc, const fs::path& name) {
    Scene s;
    s.file = name;
    for (const auto& [ptr, p] : doc.pos) s.lines[ptr] = p.line;
    const Ctx ctx(name.string(), &s.lines);
    const fs::path baseDir = name.has_parent_path() ? name.parent_path() : fs::path(".");
    const Val rootVal(ctx, doc.value, "", "");
    if (!doc.value.is_object()) rootVal.expected("a scene object at the top level");
    Obj root = rootVal.object();

    if (auto d = root.get("description")) s.description = d->str();
    const Val mesh = root.req("mesh");
    parseMeshSpec(mesh, baseDir);  // validates; the object is kept with absolute paths
    s.mesh = mesh.raw();
    {
        Obj o = mesh.object();
        auto absolutize = [&](json& obj, const std::string& key, const Val& val) {
            if (obj.contains(key) && obj[key].is_string()) obj[key] = val.path(baseDir);
        };
        for (const char* k : {"file", "surface"})
            if (o.has(k)) absolutize(s.mesh, k, o.child(k));
        if (o.has("plot3d"))
            for (const char* k : {"xyz", "q"})
                if (s.mesh["plot3d"].contains(k))
                    absolutize(s.mesh["plot3d"], k, o.child("plot3d").object().child(k));
        if (o.has("raw")) absolutize(s.mesh["raw"], "file", o.child("raw").object().child("file"));
    }

    bool hasIsovalues = false;
    if (auto m = root.get("model")) parseModel(*m, s.optics, hasIsovalues);
    if (auto t = root.get("transfer_function")) {
        s.tf = parseTf(*t);
    } else if (s.optics.model != OpticalModel::Isosurface) {
        root.req("transfer_function");  // throws: required for every volume model
    }

    s.camera.fit = true;  // no camera block: frame the mesh from the default angles
    if (auto c = root.get("camera")) {
        s.camera.fit = false;
        parseCamera(*c, s.camera);
    }
    if (auto im = root.get("image")) {
        Obj o = im->object();
        // The emulated viewport's limit (the reference renderer could go further, but one
        // scene feeds both).
        if (auto w = o.get("width"))
            s.camera.camera.width = w->integer32(1, raster::kMaxViewportExtent);
        if (auto h = o.get("height"))
            s.camera.camera.height = h->integer32(1, raster::kMaxViewportExtent);
        if (auto b = o.get("background")) {
            const auto q = b->numbers(4);
            for (size_t i = 0; i < 4; ++i) {
                if (q[i] < 0.0 || q[i] > 1.0)
                    b->at(i).fail(fmt::format("expected a value in [0, 1], got {}", q[i]));
                s.background[i] = static_cast<float>(q[i]);
            }
            for (size_t i = 0; i < 3; ++i)
                if (q[i] > q[3])
                    b->at(i).fail("background is premultiplied: colour must not exceed alpha");
        }
        o.finish();
    }
    if (auto v = root.get("variant")) {
        if (!v->isObject()) v->expected("an object");
        s.variant = v->raw();
    }
    if (auto p = root.get("profile")) {
        static const std::vector<std::string> kProfiles = {"gf3", "nv3x", "nv40", "exact"};
        s.profile = p->str();
        if (std::find(kProfiles.begin(), kProfiles.end(), s.profile) == kProfiles.end())
            p->fail(fmt::format("unknown profile '{}' (expected one of: {})", s.profile,
                                joinNames(kProfiles)));
    }
    if (auto st = root.get("set")) {
        if (!st->isObject()) st->expected("an object of knob overrides");
        for (const auto& [k, val] : st->raw().items()) {
            const Val kv(ctx, val, st->ptr() + "/" + jsonPointerToken(k), "set." + k);
            if (val.is_string())
                s.set[k] = val.get<std::string>();
            else if (val.is_number_integer())
                s.set[k] = val.dump();
            else if (val.is_number_float())
                s.set[k] = fmt::format("{}", kv.number());
            else if (val.is_boolean())
                s.set[k] = val.get<bool>() ? "true" : "false";
            else
                kv.expected("a string, number or boolean knob value");
        }
    }
    parseVolumeKeys(root, s.volume);
    root.finish();
    return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------

const std::vector<std::string>& tfPresetNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const auto& p : presets()) n.push_back(p.name);
        return n;
    }();
    return names;
}

TransferFunction tfPreset(const std::string& name, double lo, double hi, double tauScale) {
    for (const auto& p : presets()) {
        if (name != p.name) continue;
        std::vector<TfPoint> pts = p.points;
        for (TfPoint& q : pts) {
            q.s = lo + (hi - lo) * q.s;
            q.tau *= tauScale;
        }
        return TransferFunction(std::move(pts));
    }
    throw InputError(fmt::format("unknown transfer-function preset '{}' (expected one of: {})",
                                 name, joinNames(tfPresetNames())));
}

Scene parseSceneDoc(const JsonDoc& doc, const fs::path& name) { return parseDoc(doc, name); }

Scene parseScene(const std::string& text, const fs::path& name) {
    const JsonDoc doc = parseJsonWithPositions(text, name.string());
    return parseDoc(doc, name);
}

Scene loadScene(const fs::path& file) {
    requireInputFile(file, "a scene file");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(FileLoc(file.string()), "cannot open scene file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(FileLoc(file.string()), "read error");
    return parseScene(ss.str(), file);
}

TetMesh loadSceneMesh(const Scene& s, tetra::LoadReport* report, bool strict) {
    const Ctx ctx(s.file.string(), &s.lines);
    const fs::path baseDir = s.file.has_parent_path() ? s.file.parent_path() : fs::path(".");
    const MeshSpec m = parseMeshSpec(Val(ctx, s.mesh, "/mesh", "mesh"), baseDir);
    return buildMesh(m, ctx, report, strict);
}

TetMesh loadSceneFileMesh(const fs::path& file, tetra::LoadReport* report, bool strict) {
    // Only the mesh object is read and validated: the rest of the scene (transfer function,
    // camera, variant) is what a render needs, not what inspecting the mesh needs.
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(FileLoc(file.string()), "cannot open scene file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(FileLoc(file.string()), "read error");
    const JsonDoc doc = parseJsonWithPositions(ss.str(), file.string());
    std::map<std::string, int64_t> lines;
    for (const auto& [ptr, p] : doc.pos) lines[ptr] = p.line;
    const Ctx ctx(file.string(), &lines);
    const Val rootVal(ctx, doc.value, "", "");
    if (!doc.value.is_object()) rootVal.expected("a scene object at the top level");
    const fs::path baseDir = file.has_parent_path() ? file.parent_path() : fs::path(".");
    const MeshSpec m = parseMeshSpec(rootVal.object().req("mesh"), baseDir);
    return buildMesh(m, ctx, report, strict);
}

TetMesh loadMeshObject(const json& meshObject, const fs::path& baseDir, const std::string& name,
                       tetra::LoadReport* report, bool strict) {
    const Ctx ctx(name, nullptr);
    const MeshSpec m = parseMeshSpec(Val(ctx, meshObject, "", ""), baseDir);
    return buildMesh(m, ctx, report, strict);
}

Camera sceneCamera(const Scene& s, const TetMesh& mesh) {
    Camera c = s.camera.camera;
    if (!s.camera.fit) return c;
    const CameraSpec& cs = s.camera;
    Bounds3 b = mesh.bounds();
    if (!b.valid()) b = Bounds3{glm::dvec3(-1.0), glm::dvec3(1.0)};
    const glm::dvec3 center = b.center();
    double radius = 0.5 * glm::length(b.extent());
    if (!(radius > 0.0)) radius = 1.0;
    radius *= cs.margin;
    // Frame: U = up, Z0 = the azimuth-0 direction (+z projected, or +x if up is near z).
    const glm::dvec3 u = glm::normalize(c.up);
    glm::dvec3 ref = std::abs(u.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
    const glm::dvec3 z0 = glm::normalize(ref - glm::dot(ref, u) * u);
    const glm::dvec3 x0 = glm::cross(u, z0);
    const double az = cs.azimuthDeg * std::numbers::pi / 180.0;
    const double el = cs.elevationDeg * std::numbers::pi / 180.0;
    const glm::dvec3 dir =
        std::cos(el) * (std::sin(az) * x0 + std::cos(az) * z0) + std::sin(el) * u;
    double dist;
    if (c.projection == Projection::Perspective) {
        const double halfY = c.fovYDeg * std::numbers::pi / 360.0;
        const double halfX = std::atan(std::tan(halfY) * c.aspect());
        dist = radius / std::sin(std::min(halfY, halfX));
    } else {
        dist = 3.0 * radius;
        c.orthoHeight = 2.0 * radius / std::min(1.0, c.aspect());
    }
    c.target = center;
    c.eye = center + dir * dist;
    if (!cs.nearFarGiven) {
        c.zNear = std::max(dist - 1.01 * radius, 1e-3 * dist);
        c.zFar = dist + 1.01 * radius;
    }
    return c;
}

InputError sceneError(const Scene& s, const std::string& pointer, const std::string& msg) {
    return locatedError(s.file, s.lines, pointer, msg);
}

InputError sceneRenderError(const Scene& s, const InputError& e) {
    if (!e.loc().file.empty()) return e;
    const std::string& m = e.message();
    struct Topic {
        const char* word;
        const char* pointers[3];
    };
    const Topic topics[] = {
        {"lighting", {"/model/lighting", "/model/lights", "/model"}},
        {"depth cue", {"/model/depth_cue", "/model", ""}},
        {"model '", {"/model/type", "/model", ""}},
        {"orthographic", {"/camera/projection", "/camera", ""}},
        {"perspective", {"/camera/projection", "/camera", ""}},
    };
    for (const Topic& t : topics) {
        if (m.find(t.word) == std::string::npos) continue;
        for (const char* p : t.pointers)
            if (*p && s.lines.count(p)) return sceneError(s, p, m);
    }
    return sceneError(s, s.lines.count("/variant") ? "/variant" : "", m);
}

InputError locatedError(const fs::path& file, const std::map<std::string, int64_t>& lines,
                        const std::string& pointer, const std::string& msg) {
    const Ctx ctx(file.string(), &lines);
    std::string key = pointer;
    // "/variant/lut" → "variant.lut" (array indices as [i]).
    std::string dotted;
    size_t i = 0;
    while (i < key.size()) {
        const size_t j = key.find('/', i + 1);
        const size_t end = j == std::string::npos ? key.size() : j;
        std::string tok;
        for (size_t k = i + 1; k < end; ++k) {
            if (key[k] == '~' && k + 1 < end && (key[k + 1] == '0' || key[k + 1] == '1')) {
                tok += key[k + 1] == '0' ? '~' : '/';
                ++k;
            } else {
                tok += key[k];
            }
        }
        const bool index = !tok.empty() && std::all_of(tok.begin(), tok.end(), ::isdigit);
        if (index) {
            dotted += '[';
            dotted += tok;
            dotted += ']';
        } else {
            if (!dotted.empty()) dotted += '.';
            dotted += tok;
        }
        if (j == std::string::npos) break;
        i = j;
    }
    return InputError(ctx.loc(pointer), dotted.empty() ? msg : "key '" + dotted + "': " + msg);
}

tetra::Variant sceneVariant(const Scene& s, const std::vector<std::string>& assignments) {
    tetra::Variant v =
        tetra::Variant::fromJson(s.variant, [&](const std::string& key, const std::string& msg) {
            return sceneError(s, "/variant/" + key, msg);
        });
    for (const auto& a : assignments) v.setAssignment(a);
    return v;
}

}  // namespace tetrast::scene
