#include "tetra/variant.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "core/error.h"

namespace tetrast::tetra {

namespace {

std::vector<VariantKnobInfo> commonPtKnobs() {
    return {
        {"sort",
         {"auto", "none", "centroid", "mpvo", "mpvonc", "convexify"},
         "auto",
         "visibility order; auto = none for order-independent models, mpvo for convex meshes, "
         "mpvonc otherwise"},
        {"cull", {"on", "off"}, "on", "skip cells whose scalar range the TF maps to nothing"},
    };
}

// pt/stein and pt/preint: the GeForce3 texture-shader + combiner path or fixed function.
VariantKnobInfo combinerPathKnob() {
    return {"path",
            {"auto", "combiners", "fixed"},
            "auto",
            "fragment path: combiners = a texture-shader stage feeding the register combiners "
            "(the GeForce3 way); fixed = the fixed-function texture environment; auto = "
            "combiners, except fixed for float tables (no texture-shader result type exists "
            "for them)"};
}

// The table storage knob of pt/preint and pt/kraus: `values` (auto first), auto = `autoAs`
// off the exact profile (tetra/knobs.cpp LutKnobs::from).
VariantKnobInfo lutStorageKnob(std::vector<std::string> values, const std::string& help,
                               const char* autoAs) {
    return {"lut", std::move(values), "auto",
            help + "; auto = " + autoAs +
                ", or float where the profile filters textures exactly (tex.weight_bits = 0 "
                "with tex.float_linear: exact)"};
}

// How the 3D pre-integrated table is built and sized (pt/preint, pt/kraus).
void appendLutBuildKnobs(std::vector<VariantKnobInfo>& knobs) {
    knobs.push_back({"lut_build", {"full", "incremental"}, "full", "table construction"});
    knobs.push_back({"lut_size", {}, "256", "texels per scalar axis", 2, 1024});
    knobs.push_back({"lut_length", {}, "16", "texels on the length axis", 2, 256});
}

// The knobs both vicp forms read (tetra/vicp/vicp_render.cpp): vertex layout, the thickness
// image, the table sizes.
void appendVicpKnobs(std::vector<VariantKnobInfo>& knobs) {
    knobs.push_back({"layout",
                     {"float", "short"},
                     "float",
                     "vertex arrays: 15 floats per vertex (Table 1) or shorts where possible "
                     "(Table 2)"});
    knobs.push_back({"debug",
                     {"none", "thickness"},
                     "none",
                     "thickness: l / (longest edge of the drawn cells) as grey, summed over cells "
                     "(Fig. 7)"});
    knobs.push_back({"lut_size", {}, "256", "texels per scalar axis", 2, 1024});
    knobs.push_back({"lut_length", {}, "16", "texels on the length axis (3D tables)", 2, 256});
}

// slicing/tex3d (tetra/slicing/slicing_render.cpp).
MethodInfo slicingMethod() {
    MethodInfo m{
        "slicing",
        "tex3d",
        "Venkataraman & Poston 1997: the volume as one 3D texture, its tetrahedral carrier "
        "(texture coordinates x, display positions X = F(x)) cut by view-aligned planes back "
        "to front; each plane-tet polygon (triangle or quadrilateral) drawn with x "
        "interpolated, D sampled trilinearly, the TF applied after (post) or before (pre) "
        "the interpolation, over-blended",
        {}};
    m.knobs.push_back({"slices",
                       {},
                       "0",
                       "number of slices over the carrier's depth range (0: from "
                       "slice_spacing)",
                       0,
                       65536});
    m.knobs.push_back({"slice_spacing",
                       {},
                       "0",
                       "distance δ between slices in world units (0: the volume's smallest "
                       "sample spacing); ignored when slices > 0",
                       0,
                       1e9});
    m.knobs.push_back({"slices_every",
                       {},
                       "1",
                       "draw every k-th slice only (their interactive preview)",
                       1,
                       1024});
    m.knobs.push_back({"classify",
                       {"post", "pre"},
                       "post",
                       "post: D sampled, then a dependent 1D TF lookup (fragment program, or "
                       "texture shaders without one); pre: an RGBA8 3D texture of TF(D) "
                       "sampled directly (the 1997 way)"});
    m.knobs.push_back({"opacity_correction",
                       {"on", "off"},
                       "on",
                       "on: alpha = 1 − exp(−τ·δ) for the drawn spacing δ; off: the alpha "
                       "of one sample spacing whatever δ is (the paper's)"});
    m.knobs.push_back({"volume_format",
                       {"l8", "a8", "hilo16"},
                       "l8",
                       "the scalar texture (classify=post): LUMINANCE8, ALPHA8 or HILO16 "
                       "(16-bit scalar in HI)"});
    m.knobs.push_back({"tf_table",
                       {"rgba8", "rgba32f"},
                       "rgba8",
                       "the TF lookup texture (classify=post); rgba32f needs a fragment "
                       "program"});
    m.knobs.push_back({"tf_size", {}, "256", "texels of the TF lookup texture", 2, 4096});
    m.knobs.push_back(
        {"cull", {"on", "off"}, "on", "skip carrier tets whose block the TF maps to nothing"});
    return m;
}

std::vector<MethodInfo> buildRegistry() {
    std::vector<MethodInfo> r;
    {
        MethodInfo m{
            "pt", "classic",
            "Shirley & Tuchman 1990: colour and opacity at the triangle vertices on the CPU, "
            "8-bit vertex colours, Gouraud shading, back-to-front over blending",
            commonPtKnobs()};
        r.push_back(m);
    }
    {
        MethodInfo m{"pt", "stein",
                     "Stein, Becker & Max 1994: thickness and mean extinction interpolated as "
                     "texture coordinates, opacity from a 2D exponential texture, colour Gouraud "
                     "shaded",
                     commonPtKnobs()};
        m.knobs.push_back(
            {"exp_size", {}, "256", "texels per axis of the exponential texture", 2, 1024});
        m.knobs.push_back(combinerPathKnob());
        r.push_back(m);
    }
    {
        MethodInfo m{
            "pt", "preint",
            "Röttger, Kraus & Ertl 2000: s_front, s_back, thickness as texture coordinates "
            "(screen-linear) into a 3D pre-integrated table (TEXTURE_3D stage + combiners)",
            commonPtKnobs()};
        // Only what this method draws: two HILO16 lookups and a non-uniform length axis need
        // the per-fragment table coordinate of pt/kraus.
        m.knobs.push_back(lutStorageKnob({"auto", "rgba8", "float"}, "table storage", "rgba8"));
        m.knobs.push_back({"lut_scale",
                           {"uniform"},
                           "uniform",
                           "length axis (log needs method kraus's per-fragment coordinate)"});
        appendLutBuildKnobs(m.knobs);
        m.knobs.push_back(combinerPathKnob());
        r.push_back(m);
    }
    {
        MethodInfo m{"pt", "kraus",
                     "Kraus, Qiao & Ebert 2004: each tet split in object space into one small tet "
                     "per PT triangle; ARB vertex program (w = 1, attributes / w) and ARB fragment "
                     "program (divide back, thickness, table coordinate, 3D lookup, dithering); "
                     "needs ARB_fragment_program (profile nv3x, nv40 or exact)",
                     commonPtKnobs()};
        m.knobs.push_back({"interp",
                           {"perspective", "screen"},
                           "perspective",
                           "attribute interpolation: perspective-correct (divided back per "
                           "fragment) or screen-linear"});
        m.knobs.push_back({"thickness",
                           {"exact", "approx"},
                           "exact",
                           "l = eye-space distance of the front and back points, or |z_b - z_f|"});
        m.knobs.push_back(lutStorageKnob({"auto", "rgba8", "hilo16", "float"},
                                         "table storage: one RGBA8 lookup, two HILO16 lookups "
                                         "(R,G)+(B,A), or RGBA32F (NEAREST where the profile "
                                         "cannot filter float textures)",
                                         "hilo16"));
        m.knobs.push_back({"lut_scale", {"uniform", "log"}, "log", "length axis (log: eq. 1)"});
        appendLutBuildKnobs(m.knobs);
        m.knobs.push_back({"fb",
                           {"rgba8", "rgba16f", "rgba32f"},
                           "rgba8",
                           "colour buffer (overrides the profile's fb.color); float buffers blend "
                           "only where the profile's blend.float allows"});
        m.knobs.push_back({"dither",
                           {"none", "alpha", "rgb"},
                           "none",
                           "randomized rounding of the 8-bit output in the fragment program: "
                           "alpha (over blending, §4.2) or rgb (additive blending)"});
        r.push_back(m);
    }
    {
        MethodInfo m{
            "vicp", "gf3",
            "Weiler, Kraus & Ertl 2002: view-independent cell projection on the GeForce3 — "
            "12 view-independent vertices per tet, ray parameters in a !!VP1.0 program "
            "(orthographic only), minimum texture + Fig. 8 texture shaders + register "
            "combiners; emission / absorption / mip unsorted, emission_absorption sorted",
            commonPtKnobs()};
        // the GeForce3 form's own knobs first, then those both forms share
        m.knobs.push_back({"edge_fix",
                           {"on", "off"},
                           "on",
                           "§4.3: the adjacent face's classification at each edge's start vertex"});
        m.knobs.push_back({"big",
                           {},
                           "4",
                           "stand-in (in units of the tet's longest edge) for entering ray "
                           "parameters; > 1 clamps in the minimum texture. The Fig. 7 seams come "
                           "from pixel centres on a shared edge, where its weight is 0 whatever "
                           "big is",
                           1,
                           1e6});
        m.knobs.push_back({"min_tex", {}, "128", "minimum texture texels per axis", 2, 512});
        m.knobs.push_back({"min_format",
                           {"auto", "la8", "rgba8"},
                           "auto",
                           "minimum texel: LA8 (the paper; needs ts.version 3 for the constant) "
                           "or RGBA8 (min, min, 1, 1); auto = la8 when ts.version >= 3"});
        appendVicpKnobs(m.knobs);
        r.push_back(m);
    }
    {
        MethodInfo m{
            "vicp", "fragment",
            "Weiler, Kraus & Ertl 2002 §8: the same view-independent vertex arrays, the exit "
            "search per fragment in an ARB fragment program (three ray parameters from "
            "interpolated plane data, the positive minimum taken exactly): no edge artifact, "
            "orthographic and perspective cameras; needs ARB_fragment_program (profile nv3x, "
            "nv40 or exact)",
            commonPtKnobs()};
        appendVicpKnobs(m.knobs);
        r.push_back(m);
    }
    r.push_back(slicingMethod());
    return r;
}

const MethodInfo* findMethod(std::string_view alg, std::string_view method) {
    for (const MethodInfo& m : listVariants())
        if (m.algorithm == alg && m.method == method) return &m;
    return nullptr;
}

std::string allowedMethods() {
    std::string s;
    for (const MethodInfo& m : listVariants())
        s += (s.empty() ? "" : ", ") + m.algorithm + "/" + m.method;
    return s;
}

const VariantKnobInfo* findKnob(const MethodInfo& m, std::string_view name) {
    for (const VariantKnobInfo& k : m.knobs)
        if (k.name == name) return &k;
    return nullptr;
}

std::string knobNames(const MethodInfo& m) {
    std::string s = "algorithm, method";
    for (const VariantKnobInfo& k : m.knobs) s += ", " + k.name;
    return s;
}

std::string allowedValues(const VariantKnobInfo& k) {
    if (k.values.empty()) return fmt::format("a number in [{}, {}]", k.lo, k.hi);
    std::string s;
    for (const auto& v : k.values) s += (s.empty() ? "" : " | ") + v;
    return s;
}

}  // namespace

const std::vector<MethodInfo>& listVariants() {
    static const std::vector<MethodInfo> registry = buildRegistry();
    return registry;
}

std::string variantHelp() {
    std::string s;
    for (const MethodInfo& m : listVariants()) {
        s += fmt::format("{}/{}: {}\n", m.algorithm, m.method, m.help);
        for (const VariantKnobInfo& k : m.knobs)
            s += fmt::format("    {:<12} {} (default {}) — {}\n", k.name, allowedValues(k),
                             k.defaultValue, k.help);
    }
    return s;
}

Variant::Variant(const MethodInfo* info) : info_(info) {
    for (const VariantKnobInfo& k : info_->knobs) values_[k.name] = k.defaultValue;
}

Variant::Variant() : Variant(make("pt", "preint")) {}

Variant Variant::make(std::string_view algorithm, std::string_view method) {
    const MethodInfo* m = findMethod(algorithm, method);
    if (!m)
        throw InputError(fmt::format("unknown variant {}/{} (available: {})", algorithm, method,
                                     allowedMethods()));
    return Variant(m);
}

void Variant::set(std::string_view name, std::string_view value) {
    if (name == "algorithm" || name == "method") {
        const std::string alg(name == "algorithm" ? value : std::string_view(info_->algorithm));
        std::string method(name == "method" ? value : std::string_view(info_->method));
        const MethodInfo* m = findMethod(alg, method);
        if (!m && name == "algorithm")  // a new algorithm: take its first method
            for (const MethodInfo& c : listVariants())
                if (c.algorithm == alg) {
                    m = &c;
                    break;
                }
        if (!m)
            throw InputError(fmt::format("variant {} '{}' is not available (available: {})", name,
                                         value, allowedMethods()));
        // The new method's own defaults, then what was set explicitly (a default of the old
        // method is not a choice: pt/preint's lut=rgba8 must not become pt/kraus's).
        Variant next(m);
        for (const std::string& k : explicit_)
            if (findKnob(*m, k)) next.set(k, values_.at(k));
        *this = next;
        return;
    }
    const VariantKnobInfo* k = findKnob(*info_, name);
    if (!k)
        throw InputError(fmt::format("variant {}/{} has no knob '{}' (knobs: {})", info_->algorithm,
                                     info_->method, name, knobNames(*info_)));
    if (k->values.empty()) {
        double x = 0;
        const char* b = value.data();
        const char* e = b + value.size();
        auto [ptr, ec] = std::from_chars(b, e, x);
        if (ec != std::errc() || ptr != e || !std::isfinite(x) || x < k->lo || x > k->hi)
            throw InputError(
                fmt::format("variant knob {} = '{}': expected {}", name, value, allowedValues(*k)));
    } else {
        bool ok = false;
        for (const auto& v : k->values) ok = ok || v == value;
        if (!ok)
            throw InputError(
                fmt::format("variant knob {} = '{}': expected {}", name, value, allowedValues(*k)));
    }
    values_[std::string(name)] = std::string(value);
    explicit_.insert(std::string(name));
}

void Variant::setAssignment(std::string_view a) {
    const size_t eq = a.find('=');
    if (eq == std::string_view::npos || eq == 0)
        throw InputError(fmt::format("--variant '{}': expected name=value", a));
    set(a.substr(0, eq), a.substr(eq + 1));
}

Variant Variant::fromJson(const nlohmann::json& obj, const Locator& locate) {
    if (!obj.is_object()) throw InputError("variant must be an object");
    auto str = [](const nlohmann::json& v) {
        if (v.is_string()) return v.get<std::string>();
        if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
        if (v.is_number()) return fmt::format("{}", v.get<double>());
        if (v.is_boolean()) return std::string(v.get<bool>() ? "on" : "off");
        throw InputError("variant values must be strings, numbers or booleans");
    };
    Variant v = make("pt", "preint");
    auto apply = [&](const std::string& key) {
        try {
            v.set(key, str(obj[key]));
        } catch (const InputError& e) {
            if (!locate) throw;
            throw locate(key, e.message());
        }
    };
    // algorithm and method first: they decide which knobs exist.
    if (obj.contains("algorithm")) apply("algorithm");
    if (obj.contains("method")) apply("method");
    for (const auto& [k, val] : obj.items())
        if (k != "algorithm" && k != "method") apply(k);
    return v;
}

const std::string& Variant::get(std::string_view knob) const {
    auto it = values_.find(knob);
    TETRAST_CHECK(it != values_.end());
    return it->second;
}

double Variant::getNumber(std::string_view knob) const { return std::stod(get(knob)); }
int Variant::getInt(std::string_view knob) const {
    return static_cast<int>(std::lround(getNumber(knob)));
}

nlohmann::json Variant::toJson() const {
    nlohmann::json j = {{"algorithm", algorithm()}, {"method", method()}};
    for (const auto& [k, v] : values_) j[k] = v;
    return j;
}

}  // namespace tetrast::tetra
