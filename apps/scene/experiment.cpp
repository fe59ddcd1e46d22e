// Experiment-file loader (docs/experiment-format.md): strict JSON with positions, validated
// with the scene loader's helpers (validate.h); scenes are loaded through the scene loader,
// inline or from files, with RFC 7396 merge-patch overrides.
#include "apps/scene/experiment.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "apps/scene/json_lines.h"
#include "apps/scene/validate.h"
#include "core/limits.h"

namespace tetrast::scene {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

std::string readText(const fs::path& file, const FileLoc& where, const char* what) {
    requireInputFile(file, fmt::format("a {}", what), where);
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(where, fmt::format("cannot open {} '{}'", what, file.string()));
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad())
        throw InputError(where, fmt::format("read error in {} '{}'", what, file.string()));
    return ss.str();
}

// Names become directory and file names of the report.
std::string checkName(const Val& v) {
    const std::string s = v.nonEmptyStr();
    const bool ok = s.size() <= 64 && s != "." && s != ".." && s != "cache" &&
                    std::all_of(s.begin(), s.end(), [](char c) {
                        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                               (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
                    });
    if (!ok)
        v.fail(
            fmt::format("'{}' is not a usable name (expected up to 64 letters, digits, '_', "
                        "'-' or '.'; not '.', '..' or 'cache')",
                        s));
    return s;
}

// The value of a variant knob or profile knob as text, as Variant::fromJson and the scene
// loader's `set` read them.
std::string knobText(const Val& v, bool variantKnob) {
    const json& j = v.raw();
    if (j.is_string()) return j.get<std::string>();
    if (j.is_number_integer()) return j.dump();
    if (j.is_number()) return fmt::format("{}", v.number());
    if (j.is_boolean())
        return variantKnob ? (j.get<bool>() ? "on" : "off") : (j.get<bool>() ? "true" : "false");
    v.expected("a string, number or boolean knob value");
}

// The part of `doc` under `prefix`, as a document of its own (same lines).
JsonDoc subDoc(const JsonDoc& doc, const std::string& prefix) {
    JsonDoc d;
    d.value = doc.value.at(json::json_pointer(prefix));
    for (const auto& [ptr, pos] : doc.pos)
        if (ptr == prefix || ptr.starts_with(prefix + "/")) d.pos[ptr.substr(prefix.size())] = pos;
    return d;
}

struct LoadedScene {
    Scene scene;
    json doc;
};

// Scene document → Scene, keeping the document (mesh paths made absolute).
LoadedScene loadDoc(const JsonDoc& doc, const fs::path& name) {
    LoadedScene l;
    l.scene = parseSceneDoc(doc, name);
    l.doc = doc.value;
    l.doc["mesh"] = l.scene.mesh;
    return l;
}

ExperimentScene parseSceneEntry(const Val& v, const JsonDoc& doc, const fs::path& baseDir,
                                const fs::path& expFile) {
    ExperimentScene es;
    if (v.isString()) {
        const fs::path file = v.path(baseDir);
        const JsonDoc sd = parseJsonWithPositions(
            readText(file, v.ctx().loc(v.ptr()), "scene file"), file.string());
        LoadedScene l = loadDoc(sd, file);
        es.name = checkName(Val(v.ctx(), json(file.stem().string()), v.ptr(), v.key()));
        es.source = file.string();
        es.scene = std::move(l.scene);
        es.json = std::move(l.doc);
        return es;
    }
    Obj o = v.object();
    const bool hasFile = o.has("file"), hasInline = o.has("scene");
    if (hasFile == hasInline)
        v.fail(hasFile
                   ? "give either 'file' or 'scene', not both"
                   : "needs a scene: 'file' (a scene file) or 'scene' (an inline scene object)");
    if (auto n = o.get("name")) es.name = checkName(*n);
    if (hasInline) {
        if (!es.name.size()) o.req("name");  // throws: an inline scene has no file name
        const Val sv = o.child("scene");
        if (!sv.isObject()) sv.expected("a scene object");
        LoadedScene l = loadDoc(subDoc(doc, sv.ptr()), expFile);
        es.source = "inline in " + expFile.string();
        es.scene = std::move(l.scene);
        es.json = std::move(l.doc);
        o.notApplicable({"override"}, "an inline scene (write the values into it)");
    } else {
        const Val fv = o.child("file");
        const fs::path file = fv.path(baseDir);
        const JsonDoc sd = parseJsonWithPositions(
            readText(file, v.ctx().loc(fv.ptr()), "scene file"), file.string());
        LoadedScene base = loadDoc(sd, file);  // the scene file must be valid on its own
        es.source = file.string();
        if (es.name.empty())
            es.name = checkName(Val(v.ctx(), json(file.stem().string()), fv.ptr(), fv.key()));
        if (auto ov = o.get("override")) {
            if (!ov->isObject()) ov->expected("an object (a JSON merge patch of the scene)");
            // The patched document is validated again; since the file alone was valid, what
            // fails now is the override's doing, so it is located in the experiment file:
            // the override's own values at their lines, the rest at the 'file' key.
            JsonDoc merged;
            merged.value = base.doc;
            merged.value.merge_patch(ov->raw());
            merged.pos[""] = JsonPos{v.ctx().loc(fv.ptr()).line.value_or(1), 1};
            for (const auto& [ptr, pos] : subDoc(doc, ov->ptr()).pos)
                if (!ptr.empty()) merged.pos[ptr] = pos;
            LoadedScene l = loadDoc(merged, expFile);
            es.source += " with an override in " + expFile.string();
            es.scene = std::move(l.scene);
            es.json = std::move(l.doc);
        } else {
            es.scene = std::move(base.scene);
            es.json = std::move(base.doc);
        }
    }
    o.has("variants");  // read by the caller (it needs the variant names)
    o.finish();
    return es;
}

ExperimentVariant parseVariant(const Val& v) {
    ExperimentVariant ev;
    ev.pointer = v.ptr();
    Obj o = v.object();
    ev.name = checkName(o.req("name"));
    if (auto d = o.get("description")) ev.description = d->str();
    if (auto k = o.get("variant")) {
        if (!k->isObject()) k->expected("an object of variant knobs");
        Obj ko = k->object();
        for (const auto& [key, val] : k->raw().items()) {
            knobText(ko.child(key), true);  // type check
            ko.has(key);
        }
        ev.variant = k->raw();
    }
    if (auto p = o.get("profile")) {
        ev.profile = p->nonEmptyStr();
        const auto names = pipeline::Profile::presetNames();
        if (std::find(names.begin(), names.end(), ev.profile) == names.end())
            p->fail(fmt::format("unknown profile '{}' (expected one of: {})", ev.profile,
                                joinNames(names)));
    }
    if (auto st = o.get("set")) {
        Obj so = st->object();
        for (const auto& [key, val] : st->raw().items()) {
            ev.set[key] = knobText(so.child(key), false);
            so.has(key);
        }
    }
    o.finish();
    return ev;
}

Experiment parseDoc(const JsonDoc& doc, const fs::path& name) {
    Experiment e;
    e.file = name;
    for (const auto& [ptr, p] : doc.pos) e.lines[ptr] = p.line;
    const Ctx ctx(name.string(), &e.lines, "the experiment");
    const fs::path baseDir = name.has_parent_path() ? name.parent_path() : fs::path(".");
    const Val rootVal(ctx, doc.value, "", "");
    if (!doc.value.is_object()) rootVal.expected("an experiment object at the top level");
    Obj root = rootVal.object();

    if (auto d = root.get("description")) e.description = d->str();
    if (auto f = root.get("frames")) e.frames = f->integer32(1, 1000);
    if (auto w = root.get("warmup")) e.warmup = w->integer32(0, 1000);
    if (auto r = root.get("reference")) {
        Obj o = r->object();
        if (auto x = o.get("spp")) e.reference.spp = x->integer32(1, 64);
        if (auto x = o.get("mode")) {
            const std::string m = x->str();
            if (m != "exact" && m != "quadrature")
                x->fail(fmt::format("'{}' is not one of exact, quadrature", m));
            e.reference.mode = m == "exact" ? reference::IntegrationMode::Exact
                                            : reference::IntegrationMode::Quadrature;
        }
        if (auto x = o.get("epsilon")) e.reference.epsilon = x->numberIn(0.0, 0.999999);
        if (auto x = o.get("tolerance")) e.reference.tolerance = x->numberIn(1e-15, 0.1);
        o.finish();
    }
    if (auto h = root.get("heatmap_scale")) {
        if (h->isNumber()) {
            e.heatmap = HeatmapScale::Fixed;
            e.heatmapFixed = h->positive();
        } else {
            const std::string s = h->isString() ? h->str() : "";
            if (s == "scene")
                e.heatmap = HeatmapScale::Scene;
            else if (s == "variant")
                e.heatmap = HeatmapScale::Variant;
            else
                h->expected("\"scene\", \"variant\" or a number > 0");
        }
    }

    const Val vs = root.req("variants");
    const size_t nv = vs.arraySize(1, 1000, "an array of 1 to 1000 variant objects");
    std::map<std::string, size_t> byName;
    for (size_t i = 0; i < nv; ++i) {
        ExperimentVariant ev = parseVariant(vs.at(i));
        if (!byName.emplace(ev.name, i).second)
            vs.at(i).object().child("name").fail(
                fmt::format("variant name '{}' is used twice", ev.name));
        e.variants.push_back(std::move(ev));
    }

    const Val ss = root.req("scenes");
    const size_t ns = ss.arraySize(1, 1000, "an array of 1 to 1000 scenes (paths or objects)");
    std::set<std::string> sceneNames;
    for (size_t i = 0; i < ns; ++i) {
        const Val sv = ss.at(i);
        ExperimentScene es = parseSceneEntry(sv, doc, baseDir, name);
        if (!sceneNames.insert(es.name).second)
            sv.fail(
                fmt::format("scene name '{}' is used twice (give the entry a \"name\")", es.name));
        if (sv.isObject() && sv.raw().contains("variants")) {
            const Val list = sv.object().child("variants");
            const size_t n = list.arraySize(1, 1000, "an array of 1 to 1000 variant names");
            for (size_t k = 0; k < n; ++k) {
                const std::string vn = list.at(k).str();
                auto it = byName.find(vn);
                if (it == byName.end()) {
                    std::vector<std::string> names;
                    for (const auto& v : e.variants) names.push_back(v.name);
                    list.at(k).fail(fmt::format("no variant named '{}' (expected one of: {})", vn,
                                                joinNames(names)));
                }
                if (std::find(es.variants.begin(), es.variants.end(), it->second) !=
                    es.variants.end())
                    list.at(k).fail(fmt::format("variant '{}' is listed twice", vn));
                es.variants.push_back(it->second);
            }
        } else {
            for (size_t k = 0; k < nv; ++k) es.variants.push_back(k);
        }
        e.scenes.push_back(std::move(es));
    }
    root.finish();
    // Every variant must make sense for every scene it runs on: unknown knobs are errors now,
    // not rows of failures after an hour of rendering.
    for (const ExperimentScene& s : e.scenes)
        for (size_t k : s.variants) resolveVariant(e, s, e.variants[k]);
    return e;
}

// FNV-1a, 64 bit.
class Hasher {
  public:
    void bytes(const void* p, size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) {
            h_ ^= b[i];
            h_ *= 1099511628211ull;
        }
    }
    template <typename T>
    void pod(const T& v) {
        bytes(&v, sizeof v);
    }
    void str(const std::string& s) {
        pod(s.size());
        bytes(s.data(), s.size());
    }
    template <typename T>
    void vec(const std::vector<T>& v) {
        pod(v.size());
        bytes(v.data(), v.size() * sizeof(T));
    }
    uint64_t value() const { return h_; }

  private:
    uint64_t h_ = 14695981039346656037ull;
};

}  // namespace

Experiment parseExperiment(const std::string& text, const fs::path& name) {
    return parseDoc(parseJsonWithPositions(text, name.string()), name);
}

Experiment loadExperiment(const fs::path& file) {
    return parseExperiment(readText(file, FileLoc(file.string()), "experiment file"), file);
}

ResolvedVariant resolveVariant(const Experiment& e, const ExperimentScene& s,
                               const ExperimentVariant& v) {
    const Scene& sc = s.scene;
    ResolvedVariant r{tetra::Variant::fromJson(sc.variant,
                                               [&](const std::string& key, const std::string& msg) {
                                                   return sceneError(sc, "/variant/" + key, msg);
                                               }),
                      pipeline::Profile::gf3()};
    const Ctx ctx(e.file.string(), &e.lines, "the experiment");
    const Val knobs(
        ctx, v.variant, v.pointer + "/variant",
        fmt::format("variants[{}].variant", v.pointer.substr(v.pointer.rfind('/') + 1)));
    auto apply = [&](const std::string& key) {
        const Val kv(knobs.ctx(), v.variant[key], knobs.ptr() + "/" + jsonPointerToken(key),
                     knobs.key() + "." + key);
        try {
            r.variant.set(key, knobText(kv, true));
        } catch (const InputError& err) {
            kv.fail(fmt::format("{} (scene '{}')", err.message(), s.name));
        }
    };
    if (v.variant.contains("algorithm")) apply("algorithm");
    if (v.variant.contains("method")) apply("method");
    for (const auto& [key, val] : v.variant.items())
        if (key != "algorithm" && key != "method") apply(key);

    try {
        r.profile = pipeline::Profile::preset(v.profile.empty() ? sc.profile : v.profile);
    } catch (const InputError& err) {
        throw locatedError(e.file, e.lines, v.pointer + "/profile", err.message());
    }
    for (const auto& [k, val] : sc.set) {
        try {
            r.profile.setKnob(k, val);
        } catch (const InputError& err) {
            throw sceneError(sc, "/set/" + jsonPointerToken(k), err.message());
        }
    }
    for (const auto& [k, val] : v.set) {
        try {
            r.profile.setKnob(k, val);
        } catch (const InputError& err) {
            throw locatedError(e.file, e.lines, v.pointer + "/set/" + jsonPointerToken(k),
                               err.message());
        }
    }
    return r;
}

std::string referenceHash(const ExperimentScene& s, const TetMesh& mesh, const Camera& camera,
                          const ReferenceSpec& ref) {
    Hasher h;
    h.str("tetrast reference cache v1");
    h.vec(mesh.x);
    h.vec(mesh.y);
    h.vec(mesh.z);
    h.vec(mesh.tets);
    if (mesh.hasScalar()) {
        const auto sc = mesh.scalar();
        h.pod(sc.size());
        h.bytes(sc.data(), sc.size() * sizeof(double));
    }
    // As written: a TF or model option added later changes the text, hence the key.
    h.str(s.json.contains("transfer_function") ? s.json["transfer_function"].dump() : "-");
    h.str(s.json.contains("model") ? s.json["model"].dump() : "-");
    h.pod(static_cast<int>(camera.projection));
    for (const glm::dvec3& v : {camera.eye, camera.target, camera.up}) {
        h.pod(v.x);
        h.pod(v.y);
        h.pod(v.z);
    }
    for (double d : {camera.fovYDeg, camera.orthoHeight, camera.zNear, camera.zFar}) h.pod(d);
    h.pod(camera.width);
    h.pod(camera.height);
    for (float f : s.scene.background) h.pod(f);
    h.pod(ref.spp);
    h.pod(static_cast<int>(ref.mode));
    h.pod(ref.epsilon);
    h.pod(ref.tolerance);
    return fmt::format("{:016x}", h.value());
}

}  // namespace tetrast::scene
