// The `volume`, `carrier` and `morph` objects of a scene (volume_scene.h).
#include "apps/scene/volume_scene.h"

#include <fmt/format.h>

#include "apps/scene/scene.h"
#include "apps/scene/validate.h"

namespace tetrast::scene {

using namespace detail;  // Val, Obj (validate.h)

namespace {

void parseMorph(const Val& v, tetra::slicing::Morph& m) {
    Obj o = v.object();
    const std::string type = o.req("type").str();
    if (type == "identity") {
        o.finish();
        return;
    }
    if (type != "affine")
        o.failKey("type",
                  fmt::format("unknown morph type '{}' (expected identity or affine)", type));
    m.affine = true;
    if (auto mat = o.get("matrix")) {
        mat->arraySize(3, 3, "3 rows of 3 numbers");
        for (size_t r = 0; r < 3; ++r) {
            const glm::dvec3 row = mat->at(r).vec3();
            for (int c = 0; c < 3; ++c) m.matrix[c][int(r)] = row[c];  // glm: [column][row]
        }
    }
    if (auto off = o.get("offset")) m.offset = off->vec3();
    const double det = glm::determinant(m.matrix);
    if (!(det > 0.0))
        (o.has("matrix") ? o.child("matrix") : v)
            .fail(fmt::format("the matrix has determinant {} (≤ 0): it folds every tet", det));
    o.finish();
}

}  // namespace

void parseVolumeKeys(Obj& root, VolumeSpec& spec) {
    if (auto v = root.get("volume")) {
        Obj o = v->object();
        if (auto r = o.get("range")) {
            const auto q = r->numbers(2);
            if (!(q[0] < q[1]))
                r->fail(fmt::format("expected [lo, hi] with lo < hi, got [{}, {}]", q[0], q[1]));
            spec.range = std::array<double, 2>{q[0], q[1]};
        }
        o.finish();
    }
    if (auto c = root.get("carrier")) {
        Obj o = c->object();
        if (auto b = o.get("block")) spec.block = b->integer32(1, 1024);
        if (auto s = o.get("split")) {
            spec.split = s->integer32(5, 6);
        }
        o.finish();
    }
    if (auto m = root.get("morph")) parseMorph(*m, spec.morph);
}

SceneVolume loadSceneVolume(const Scene& s, const TetMesh& mesh) {
    SceneVolume out;
    const std::string where = s.file.string();
    try {
        out.volume = tetra::slicing::volumeFromGridMesh(mesh, "mesh");
    } catch (const InputError& e) {
        throw sceneError(s, "/mesh", e.message());
    }
    if (const auto& r = s.volume.range) {
        if ((*r)[0] > out.volume.minValue || (*r)[1] < out.volume.maxValue)
            throw sceneError(
                s, "/volume/range",
                fmt::format("[{}, {}] must contain the data's range [{}, {}] (values outside "
                            "would clamp in the texture but not in the reference)",
                            (*r)[0], (*r)[1], out.volume.minValue, out.volume.maxValue));
        out.volume.minValue = (*r)[0];
        out.volume.maxValue = (*r)[1];
    }
    try {
        out.carrier =
            tetra::slicing::makeCarrier(out.volume, s.volume.block, s.volume.split, s.volume.morph);
    } catch (const InputError& e) {
        throw sceneError(s, s.lines.count("/morph") ? "/morph" : "/carrier", e.message());
    }
    return out;
}

void attachSceneVolume(tetra::RenderRequest& rq, const Scene& s, const TetMesh& mesh,
                       std::optional<SceneVolume>& slot) {
    if (rq.variant.algorithm() != "slicing") return;
    if (!slot) slot = loadSceneVolume(s, mesh);
    rq.volume = &slot->volume;
    rq.carrier = &slot->carrier;
}

}  // namespace tetrast::scene
