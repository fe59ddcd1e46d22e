#include "pipeline/profile.h"

#include <charconv>
#include <functional>

#include "core/error.h"

namespace tetrast::pipeline {

Profile Profile::gf3() {
    Profile p;
    p.name = "gf3";
    p.vp = VertexKnobs{};  // NV_vertex_program: binary32 RTZ, FTZ
    p.ff.transform = Precision::Binary32;
    p.raster.subpixelBits = 4;  // [?] hardware lore (docs/pipeline.md §3.2)
    p.raster.interp = Precision::Binary32;
    p.raster.colorBits = 8;
    p.tex = raster::TextureKnobs{};
    p.tex.floatLinear = false;  // no float textures on NV2x; NEAREST-only like nv3x
    p.blend.floatBlend = raster::FloatBlend::None;
    p.fb = FramebufferKnobs{};
    p.ts = TextureShaderKnobs{};  // 4 stages, NV_texture_shader2, binary32
    // NV2x: 8 general combiners [?], 9-bit k/255 rounded to nearest on register writes [R].
    p.combiner = CombinerKnobs{};
    p.fp.available = false;  // no ARB_fragment_program on NV2x
    return p;
}

Profile Profile::nv3x() {
    Profile p = gf3();
    p.name = "nv3x";
    p.fp.available = true;
    p.ts.version = 3;  // NV_texture_shader3 (NV25 and later)
    p.raster.subpixelBits = 8;
    p.tex.floatLinear = false;                      // NV_float_buffer: float textures NEAREST
    p.blend.floatBlend = raster::FloatBlend::None;  // NV_float_buffer: no blending
    // ARB_fragment_program on NV3x: fp32 registers; `fastest` stays fp32 unless fp.fastest =
    // binary16 is set (§3.3 [R]).  Limits as GeForce FX drivers report them [?].
    p.fp.arith = FpArith::Binary32;
    p.fp.fastest = FpArith::Binary32;
    p.fp.limits = FpLimits{1024, 1024, 1024, 1024, 32, 512, 10, 256, 512};
    return p;
}

Profile Profile::nv40() {
    Profile p = nv3x();
    p.name = "nv40";
    p.tex.floatLinear = true;                       // fp16 filtering [?]
    p.blend.floatBlend = raster::FloatBlend::Half;  // fp16 blending, fp32 not blendable
    p.fp.limits = FpLimits{4096, 4096, 4096, 4096, 32, 1024, 10, 256, 512};  // [?]
    return p;
}

Profile Profile::exact() {
    Profile p;
    p.name = "exact";
    p.vp.nvArith = VpArith::Binary64;
    p.vp.arbArith = VpArith::Binary64;
    p.vp.rcp = VpRcp::Exact;
    p.vp.explog = VpExpLog::Accurate;
    p.fp.arith = FpArith::Binary64;
    p.fp.fastest = FpArith::Binary64;
    p.fp.limits = FpLimits{4096, 4096, 4096, 4096, 32, 1024, 10, 256, 512};
    p.ff.transform = Precision::Binary64;
    // 16 sub-pixel bits (2^-17 px) with exact 64-bit integer edges stand in for unsnapped
    // binary64 edges: watertight by construction, interpolation in binary64.
    p.raster.subpixelBits = 16;
    p.raster.interp = Precision::Binary64;
    p.raster.colorBits = 0;
    p.tex.weightBits = 0;
    p.tex.resultBits8 = 0;
    p.tex.resultBits16 = 0;
    p.tex.floatLinear = true;
    p.blend.floatBlend = raster::FloatBlend::All;
    p.fb.color = raster::ColorFormat::RGBA64F;
    p.fb.depth = raster::DepthFormat::Float64;
    p.ts.version = 3;
    p.ts.arith = TsArith::Binary64;
    p.combiner.arith = CombArith::Float;
    return p;
}

std::vector<std::string> Profile::presetNames() { return {"gf3", "nv3x", "nv40", "exact"}; }

Profile Profile::preset(std::string_view name) {
    if (name == "gf3") return gf3();
    if (name == "nv3x") return nv3x();
    if (name == "nv40") return nv40();
    if (name == "exact") return exact();
    throw InputError(
        fmt::format("unknown profile '{}'; expected one of gf3, nv3x, nv40, exact", name));
}

namespace {

struct Knob {
    KnobInfo info;
    std::function<std::string(const Profile&)> get;
    // Returns false if the value is not accepted.
    std::function<bool(Profile&, std::string_view)> set;
};

template <class E>
using Choices = std::vector<std::pair<const char*, E>>;

// The choices of a knob spelt like the enum's names (EnumNames order).
template <class E, size_t N>
Choices<E> choicesOf(const EnumNames<E, N>& names) {
    Choices<E> c;
    for (size_t i = 0; i < N; ++i) c.emplace_back(names.name(names.value(i)), names.value(i));
    return c;
}

template <class E>
std::string choiceList(const Choices<E>& c) {
    std::string s;
    for (const auto& [n, v] : c) {
        if (!s.empty()) s += " | ";
        s += n;
    }
    return s;
}

template <class E, class Member>
Knob enumKnob(const char* name, const char* help, Choices<E> choices, Member member,
              std::vector<std::string> aliases = {}) {
    Knob k;
    k.info = KnobInfo{name, choiceList(choices), help, std::move(aliases)};
    k.get = [choices, member](const Profile& p) -> std::string {
        const E v = member(const_cast<Profile&>(p));
        for (const auto& [n, e] : choices)
            if (e == v) return n;
        return "?";
    };
    k.set = [choices, member](Profile& p, std::string_view text) {
        for (const auto& [n, e] : choices)
            if (text == n) {
                member(p) = e;
                return true;
            }
        return false;
    };
    return k;
}

template <class Member>
Knob intKnob(const char* name, const char* help, int lo, int hi, Member member,
             std::vector<std::string> aliases = {}, const char* extra = nullptr) {
    Knob k;
    std::string values = fmt::format("{}..{}", lo, hi);
    if (extra) values += extra;
    k.info = KnobInfo{name, values, help, std::move(aliases)};
    k.get = [member](const Profile& p) { return std::to_string(member(const_cast<Profile&>(p))); };
    k.set = [lo, hi, member](Profile& p, std::string_view text) {
        int v = 0;
        const auto* end = text.data() + text.size();
        const auto r = std::from_chars(text.data(), end, v);
        if (r.ec != std::errc() || r.ptr != end || v < lo || v > hi) return false;
        member(p) = v;
        return true;
    };
    return k;
}

Knob boolKnob(const char* name, const char* help, std::function<bool&(Profile&)> member) {
    return enumKnob<bool>(name, help, {{"true", true}, {"false", false}},
                          [member](Profile& p) -> bool& { return member(p); });
}

const Choices<Precision> kPrecision = {{"binary32", Precision::Binary32},
                                       {"binary64", Precision::Binary64}};
const Choices<VpArith> kVpArith = {
    {"rtz", VpArith::Binary32Rtz}, {"rne", VpArith::Binary32Rne}, {"binary64", VpArith::Binary64}};
const Choices<FpArith> kFpArith = choicesOf(kFpArithNames);
const Choices<raster::FixRound> kFixRound = choicesOf(raster::kFixRoundNames);

// vp.*: the vertex-program ALU.
void addVertexProgramKnobs(std::vector<Knob>& k) {
    k.push_back(enumKnob<VpArith>("vp.nv_arith", "NV_vertex_program ALU arithmetic", kVpArith,
                                  [](Profile& p) -> VpArith& { return p.vp.nvArith; }));
    k.push_back(enumKnob<VpArith>("vp.arb_arith", "ARB_vertex_program ALU arithmetic", kVpArith,
                                  [](Profile& p) -> VpArith& { return p.vp.arbArith; }));
    k.push_back(enumKnob<VpRcp>("vp.rcp", "RCP/RSQ: correctly rounded or 22-bit mantissa",
                                {{"exact", VpRcp::Exact}, {"approx22", VpRcp::Approx22}},
                                [](Profile& p) -> VpRcp& { return p.vp.rcp; }));
    k.push_back(enumKnob<VpExpLog>(
        "vp.explog", "EXP.z/LOG.z/LIT power: accurate or perturbed to the 2^-11 bound",
        {{"accurate", VpExpLog::Accurate}, {"spec_worst", VpExpLog::SpecWorst}},
        [](Profile& p) -> VpExpLog& { return p.vp.explog; }));
    k.push_back(enumKnob<VpDenormMoves>(
        "vp.denorm_moves",
        "MOV/SWZ/DST copies in a denormal-flushing ALU: denormals read as 0, or bits kept",
        {{"flush", VpDenormMoves::Flush}, {"keep", VpDenormMoves::Keep}},
        [](Profile& p) -> VpDenormMoves& { return p.vp.denormMoves; }));
}

// fp.*: the fragment-program registers and resource limits.
void addFragmentProgramKnobs(std::vector<Knob>& k) {
    k.push_back(boolKnob("fp.available",
                         "ARB_fragment_program exposed (algorithms that need it refuse to run "
                         "without it; the stage itself runs on any profile)",
                         [](Profile& p) -> bool& { return p.fp.available; }));
    k.push_back(enumKnob<FpArith>(
        "fp.arith", "ARB_fragment_program register format (results rounded to nearest)", kFpArith,
        [](Profile& p) -> FpArith& { return p.fp.arith; }));
    k.push_back(enumKnob<FpArith>("fp.fastest",
                                  "register format for OPTION ARB_precision_hint_fastest programs",
                                  kFpArith, [](Profile& p) -> FpArith& { return p.fp.fastest; }));
    k.push_back(enumKnob<FpMad>(
        "fp.mad",
        "MAD/DP3/DP4/DPH: products and sums each rounded, multiply-adds fused, or binary64",
        {{"separate", FpMad::Separate}, {"fused", FpMad::Fused}, {"wide", FpMad::Wide}},
        [](Profile& p) -> FpMad& { return p.fp.mad; }));
    k.push_back(enumKnob<FpFrc>("fp.frc",
                                "FRC: results that round to 1.0 give the largest value below 1, "
                                "or stay 1.0",
                                {{"below_one", FpFrc::BelowOne}, {"rounded", FpFrc::Rounded}},
                                [](Profile& p) -> FpFrc& { return p.fp.frc; }));
    struct LimitKnob {
        const char* name;
        const char* help;
        int lo, hi;
        int FpLimits::*field;
    };
    static constexpr LimitKnob kLimits[] = {
        {"fp.max_instructions", "MAX_PROGRAM_INSTRUCTIONS (ALU + texture)", 72, 65536,
         &FpLimits::instructions},
        {"fp.max_alu", "MAX_PROGRAM_ALU_INSTRUCTIONS", 48, 65536, &FpLimits::alu},
        {"fp.max_tex", "MAX_PROGRAM_TEX_INSTRUCTIONS (TEX TXP TXB KIL)", 24, 65536, &FpLimits::tex},
        {"fp.max_indirections", "MAX_PROGRAM_TEX_INDIRECTIONS", 4, 65536, &FpLimits::indirections},
        {"fp.max_temps", "MAX_PROGRAM_TEMPORARIES", 16, 256, &FpLimits::temps},
        {"fp.max_params", "MAX_PROGRAM_PARAMETERS (allocated slots)", 24, 4096, &FpLimits::params},
        {"fp.max_attribs", "MAX_PROGRAM_ATTRIBS", 10, 12, &FpLimits::attribs},
        {"fp.max_env", "MAX_PROGRAM_ENV_PARAMETERS", 24, 512, &FpLimits::env},
        {"fp.max_local", "MAX_PROGRAM_LOCAL_PARAMETERS", 24, 512, &FpLimits::local},
    };
    for (const LimitKnob& l : kLimits) {
        const auto field = l.field;
        k.push_back(intKnob(l.name, l.help, l.lo, l.hi,
                            [field](Profile& p) -> int& { return p.fp.limits.*field; }));
    }
}

// ff.*, raster.*: transform, rasterisation and interpolation.
void addRasterKnobs(std::vector<Knob>& k) {
    using raster::FillRule;
    k.push_back(enumKnob<Precision>(
        "ff.transform", "fixed-function MVP transform arithmetic (round to nearest)", kPrecision,
        [](Profile& p) -> Precision& { return p.ff.transform; }));
    k.push_back(intKnob("raster.subpixel_bits",
                        "fraction bits of snapped window coordinates (exact int64 edges)",
                        raster::kMinSubpixelBits, raster::kMaxSubpixelBits,
                        [](Profile& p) -> int& { return p.raster.subpixelBits; }));
    k.push_back(enumKnob<FillRule>("raster.fill_rule",
                                   "which edge owns fragment centres exactly on it",
                                   {{"top_left", FillRule::TopLeft},
                                    {"top_right", FillRule::TopRight},
                                    {"bottom_left", FillRule::BottomLeft},
                                    {"bottom_right", FillRule::BottomRight}},
                                   [](Profile& p) -> FillRule& { return p.raster.fillRule; }));
    k.push_back(enumKnob<Precision>(
        "raster.interp", "clipping, setup and attribute/depth interpolation arithmetic", kPrecision,
        [](Profile& p) -> Precision& { return p.raster.interp; }));
    k.push_back(intKnob(
        "raster.color_bits", "COL0/COL1 quantised to k/(2^m-1) after interpolation (0 = off)", 0,
        16, [](Profile& p) -> int& { return p.raster.colorBits; }, {}, " (0 = off)"));
}

// tex.*: texel decode, filtering and upload.
void addTextureKnobs(std::vector<Knob>& k) {
    using raster::SignedDecode;
    k.push_back(intKnob(
        "tex.weight_bits", "fraction bits of filter weights (0 = exact)", 0, 16,
        [](Profile& p) -> int& { return p.tex.weightBits; }, {"filter.weight_bits"},
        " (0 = exact)"));
    k.push_back(intKnob(
        "tex.result_bits8", "result grid of filtered 8-bit formats (0 = none)", 0, 16,
        [](Profile& p) -> int& { return p.tex.resultBits8; }, {}, " (0 = none)"));
    k.push_back(intKnob(
        "tex.result_bits16", "result grid of filtered HILO16 (0 = none)", 0, 24,
        [](Profile& p) -> int& { return p.tex.resultBits16; }, {}, " (0 = none)"));
    k.push_back(boolKnob("tex.float_linear", "LINEAR filtering allowed on float textures",
                         [](Profile& p) -> bool& { return p.tex.floatLinear; }));
    k.push_back(enumKnob<SignedDecode>(
        "tex.signed_decode", "signed texel decode: NVIDIA c/2^(n-1) or GL (2c+1)/(2^n-1)",
        {{"nvidia", SignedDecode::Nvidia}, {"gl", SignedDecode::Gl}},
        [](Profile& p) -> SignedDecode& { return p.tex.signedDecode; }));
    k.push_back(enumKnob<raster::FixRound>(
        "tex.upload_round", "rounding of float texels to fixed-point codes at upload", kFixRound,
        [](Profile& p) -> raster::FixRound& { return p.tex.uploadRound; }));
}

// color.*, blend.*, fb.*: colour conversion, blending and the framebuffer formats.
void addOutputKnobs(std::vector<Knob>& k) {
    using raster::BlendArith8;
    using raster::ColorFormat;
    using raster::DepthFormat;
    using raster::FloatBlend;
    k.push_back(enumKnob<raster::FixRound>(
        "color.tie", "float colour -> fixed point rounding (final colour, alpha ref, blend)",
        kFixRound, [](Profile& p) -> raster::FixRound& { return p.color.tie; }));
    k.push_back(enumKnob<BlendArith8>(
        "blend.arith8", "RGBA8 blender: exactly rounded or fixed-point hardware model",
        {{"exact", BlendArith8::Exact}, {"hw", BlendArith8::HwApprox}},
        [](Profile& p) -> BlendArith8& { return p.blend.arith8; }));
    k.push_back(enumKnob<FloatBlend>("blend.float", "float colour buffers that may blend",
                                     choicesOf(raster::kFloatBlendNames),
                                     [](Profile& p) -> FloatBlend& { return p.blend.floatBlend; }));
    k.push_back(enumKnob<ColorFormat>("fb.color", "colour buffer format",
                                      choicesOf(raster::kColorFormatNames),
                                      [](Profile& p) -> ColorFormat& { return p.fb.color; }));
    k.push_back(enumKnob<DepthFormat>(
        "fb.depth", "depth buffer format",
        {{"fixed24", DepthFormat::Fixed24}, {"float64", DepthFormat::Float64}},
        [](Profile& p) -> DepthFormat& { return p.fb.depth; }));
}

// ts.*: NV_texture_shader.
void addTextureShaderKnobs(std::vector<Knob>& k) {
    k.push_back(intKnob("ts.stages", "texture shader stages (texture units running a shader op)", 1,
                        8, [](Profile& p) -> int& { return p.ts.stages; }));
    k.push_back(intKnob(
        "ts.version", "NV_texture_shader level: 1, 2 (3D ops) or 3 (HILO/affine/pass-through ops)",
        1, 3, [](Profile& p) -> int& { return p.ts.version; }));
    k.push_back(enumKnob<TsArith>(
        "ts.arith", "texture shader coordinate math (dot products, q divisions, offsets)",
        {{"binary32", TsArith::Binary32}, {"binary64", TsArith::Binary64}},
        [](Profile& p) -> TsArith& { return p.ts.arith; }));
    k.push_back(enumKnob<TsAlphaRgb>(
        "ts.alpha_rgb",
        "RGB of an ALPHA texel in the TEXTUREi register: one (Table 3.E) or zero (combiners)",
        {{"one", TsAlphaRgb::One}, {"zero", TsAlphaRgb::Zero}},
        [](Profile& p) -> TsAlphaRgb& { return p.ts.alphaRgb; }));
}

// combiner.*: NV_register_combiners.
void addCombinerKnobs(std::vector<Knob>& k) {
    k.push_back(intKnob("combiner.stages",
                        "MAX_GENERAL_COMBINERS: general combiner stages available (spec: >= 2)", 2,
                        8, [](Profile& p) -> int& { return p.combiner.stages; }));
    k.push_back(intKnob("combiner.bits",
                        "signed combiner register width: value k/(2^(bits-1)-1), 9 = k/255", 2, 16,
                        [](Profile& p) -> int& { return p.combiner.bits; }));
    k.push_back(enumKnob<CombRound>(
        "combiner.round",
        "combiner rounding: on register writes only or also after each product; nearest "
        "(half up) or truncate (floor)",
        choicesOf(kCombRoundNames), [](Profile& p) -> CombRound& { return p.combiner.round; }));
    k.push_back(enumKnob<CombArith>("combiner.arith",
                                    "combiner arithmetic: fixed point grid or binary64 (float)",
                                    {{"fixed", CombArith::Fixed}, {"float", CombArith::Float}},
                                    [](Profile& p) -> CombArith& { return p.combiner.arith; }));
}

// Every knob, in the order `knobHelp` lists them.
std::vector<Knob> buildKnobs() {
    std::vector<Knob> k;
    addVertexProgramKnobs(k);
    addFragmentProgramKnobs(k);
    addRasterKnobs(k);
    addTextureKnobs(k);
    addOutputKnobs(k);
    addTextureShaderKnobs(k);
    addCombinerKnobs(k);
    return k;
}

const std::vector<Knob>& knobs() {
    static const std::vector<Knob> k = buildKnobs();
    return k;
}

const Knob* findKnob(std::string_view name) {
    for (const Knob& k : knobs()) {
        if (k.info.name == name) return &k;
        for (const auto& a : k.info.aliases)
            if (a == name) return &k;
    }
    return nullptr;
}

std::string knobNameList() {
    std::string s;
    for (const Knob& k : knobs()) {
        if (!s.empty()) s += ", ";
        s += k.info.name;
    }
    return s;
}

}  // namespace

void Profile::setKnob(std::string_view knobName, std::string_view value) {
    const Knob* k = findKnob(knobName);
    if (!k)
        throw InputError(
            fmt::format("unknown knob '{}'; valid knobs: {}", knobName, knobNameList()));
    if (!k->set(*this, value))
        throw InputError(fmt::format("knob {}: bad value '{}'; expected {}", k->info.name, value,
                                     k->info.values));
}

void Profile::setKnobAssignment(std::string_view assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string_view::npos || eq == 0)
        throw InputError(fmt::format("--set '{}': expected knob=value, e.g. raster.subpixel_bits=4",
                                     assignment));
    setKnob(assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string Profile::knob(std::string_view knobName) const {
    const Knob* k = findKnob(knobName);
    if (!k)
        throw InputError(
            fmt::format("unknown knob '{}'; valid knobs: {}", knobName, knobNameList()));
    return k->get(*this);
}

std::vector<std::pair<std::string, std::string>> Profile::knobValues() const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const Knob& k : knobs()) out.emplace_back(k.info.name, k.get(*this));
    return out;
}

const std::vector<KnobInfo>& listKnobs() {
    static const std::vector<KnobInfo> infos = [] {
        std::vector<KnobInfo> v;
        for (const Knob& k : knobs()) v.push_back(k.info);
        return v;
    }();
    return infos;
}

std::string knobHelp() {
    const Profile presets[] = {Profile::gf3(), Profile::nv3x(), Profile::nv40(), Profile::exact()};
    std::string s = "knob  [accepted values]  gf3 / nv3x / nv40 / exact — what it controls\n";
    for (const Knob& k : knobs()) {
        s += fmt::format("  {}  [{}]  {} / {} / {} / {} — {}", k.info.name, k.info.values,
                         k.get(presets[0]), k.get(presets[1]), k.get(presets[2]), k.get(presets[3]),
                         k.info.help);
        for (const auto& a : k.info.aliases) s += fmt::format(" (alias {})", a);
        s += "\n";
    }
    return s;
}

}  // namespace tetrast::pipeline
