// The Device's bound state and its derivation (device.h): the setters record
// what the application set in PipelineState and mark the parts they change dirty; derive()
// rebuilds those parts once, at the next draw — the raster state, the vertex and fragment
// stages, the fragment key, the routine the key selects (through the routine cache), and the
// draw context the tile routines read.
#include <algorithm>

#include "core/error.h"
#include "pipeline/device/internal.h"

namespace tetrast::pipeline {

using raster::Rect;
using namespace device_detail;

// ---- the bound state -------------------------------------------------------------------------

DeviceScratch::DeviceScratch() : pools_(std::make_unique<Pools>()) {}
DeviceScratch::~DeviceScratch() = default;

DeviceScratch& DeviceScratch::process() {
    static DeviceScratch scratch;
    return scratch;
}

size_t DeviceScratch::idle() const { return pools_->f32.idle() + pools_->f64.idle(); }

Device::Device(Profile profile, DeviceScratch* scratch)
    : profile_(std::move(profile)),
      impl_(std::make_unique<Impl>()),
      scratch_(scratch ? scratch : &DeviceScratch::process()) {
    for (auto& c : state_.current) c = {0.0, 0.0, 0.0, 1.0};
    state_.current[kAttribColor0] = {1.0, 1.0, 1.0, 1.0};
}
Device::~Device() = default;

void Device::setProfile(const Profile& p) {
    profile_ = p;
    impl_->cache.clear();
    dirty_ = kDirtyAll;
}

void Device::resize(int width, int height) {
    fb_ = raster::Framebuffer(width, height, profile_.fb.color, profile_.fb.depth);
    state_.viewport = raster::Viewport{0, 0, width, height};
    dirty_ = kDirtyAll;  // the framebuffer's size and formats
}

void Device::clear(const std::array<double, 4>& rgba, double depth) {
    fb_.clearColor(rgba, profile_.color);
    fb_.clearDepth(depth);
}

void Device::setViewport(int x, int y, int width, int height) {
    if (width <= 0 || height <= 0)
        throw InputError(fmt::format("viewport size {}x{} must be positive", width, height));
    set(state_.viewport, raster::Viewport{x, y, width, height}, kDirtyRaster);
}

void Device::setDepthRange(double nearZ, double farZ) {
    state_.depthNear = std::clamp(nearZ, 0.0, 1.0);
    state_.depthFar = std::clamp(farZ, 0.0, 1.0);
    dirty_ |= kDirtyRaster;
}

void Device::setCurrentAttrib(int a, const std::array<double, 4>& v) {
    if (a < 0 || a >= kVertexAttribs)
        throw InputError(fmt::format("vertex attribute {} out of range 0..15", a));
    state_.current[size_t(a)] = v;
}

namespace {
void checkUnit(int unit) {
    if (unit < 0 || unit >= kMaxTextureUnits)
        throw InputError(
            fmt::format("texture unit {} out of range 0..{}", unit, kMaxTextureUnits - 1));
}
}  // namespace

void Device::bindTexture(int unit, std::shared_ptr<const raster::Texture> tex,
                         const raster::SamplerState& sampler) {
    checkUnit(unit);
    state_.units[size_t(unit)].texture = std::move(tex);
    state_.units[size_t(unit)].sampler = sampler;
    dirty_ |= kDirtyFragment;
}
void Device::setTexEnv(int unit, TexEnvMode mode) {
    checkUnit(unit);
    set(state_.units[size_t(unit)].env, mode, kDirtyFragment);
}
void Device::enableTexture(int unit, bool on) {
    checkUnit(unit);
    set(state_.units[size_t(unit)].enabled, on, kDirtyFragment);
}

// ---- derivation ------------------------------------------------------------------------------

namespace {

// Viewport, depth range, faces and the scissor clipped to the viewport and the framebuffer.
void deriveRaster(const PipelineState& s, const Profile& profile, const raster::Framebuffer& fb,
                  DrawInputs& in) {
    in.rs.viewport = s.viewport;
    in.rs.depthNear = s.depthNear;
    in.rs.depthFar = s.depthFar;
    in.rs.subpixelBits = profile.raster.subpixelBits;
    in.rs.fillRule = profile.raster.fillRule;
    in.rs.cull = s.cull;
    in.rs.frontFace = s.front;
    Rect sc{std::max(0, s.viewport.x), std::max(0, s.viewport.y),
            std::min(fb.width(), s.viewport.x + s.viewport.width),
            std::min(fb.height(), s.viewport.y + s.viewport.height)};
    if (s.scissor) {
        sc.x0 = std::max(sc.x0, s.scissor->x0);
        sc.y0 = std::max(sc.y0, s.scissor->y0);
        sc.x1 = std::min(sc.x1, s.scissor->x1);
        sc.y1 = std::min(sc.y1, s.scissor->y1);
    }
    in.rs.scissor = sc;
    raster::validateRasterState(in.rs);
    in.guard = raster::guardBandFor(s.viewport);
}

// Fixed-function units: enabled with a texture bound.
std::array<TexEnvUnit, kMaxTextureUnits> fixedFunctionUnits(const PipelineState& s) {
    std::array<TexEnvUnit, kMaxTextureUnits> ff{};
    for (int u = 0; u < kMaxTextureUnits; ++u) {
        const PipelineState::Unit& un = s.units[size_t(u)];
        if (un.enabled && un.texture)
            ff[size_t(u)] = TexEnvUnit{1, un.env, raster::baseFormat(un.texture->format())};
    }
    return ff;
}

// The bound fragment stage, or the fixed-function one for the units.
void selectFragmentStage(const PipelineState& s,
                         const std::array<TexEnvUnit, kMaxTextureUnits>& ffUnits, DerivedState& d) {
    d.ffFrag.reset();
    if (!s.fragmentStage) d.ffFrag = std::make_unique<FixedFunctionFragmentStage>(ffUnits);
    d.in.fstage = s.fragmentStage ? s.fragmentStage.get() : d.ffFrag.get();
    d.in.spec = d.in.fstage->inputs();
}

// The bound vertex stage, or the fixed-function one for the MVP; the outputs the fragment
// stage reads.
void selectVertexStage(const PipelineState& s, const Profile& profile, DerivedState& d) {
    d.ffVert.reset();
    if (!s.vertexStage) d.ffVert.emplace(s.mvp, profile.ff.transform);
    d.in.vstage = s.vertexStage ? s.vertexStage.get() : &*d.ffVert;
    if (!(d.in.vstage->outputsWritten() & (1u << kOutHpos)))
        TETRAST_UNSUPPORTED(
            fmt::format("vertex stage '{}' does not write HPOS", d.in.vstage->name()));
    d.in.neededOutputs = uint16_t(1u << kOutHpos);
    for (int g = 0; g < kVaryingGroups; ++g)
        if (d.in.spec.groups & (1u << g))
            d.in.neededOutputs = uint16_t(d.in.neededOutputs | (1u << varyingSource(g)));
}

// The per-fragment operations' parameters.
struct FragmentOps {
    raster::AlphaTestParams alpha;
    raster::DepthTestParams depth;
    raster::ColorWriteParams cw;
};

FragmentOps deriveFragmentOps(const PipelineState& s, const Profile& profile,
                              const raster::Framebuffer& fb) {
    const raster::ColorFormat cf = fb.colorFormat();
    return FragmentOps{raster::deriveAlphaTest(s.alpha, cf, profile.color),
                       raster::deriveDepthTest(s.depth, fb.depthFormat()),
                       raster::deriveColorWrite(s.blend, cf, profile.blend, profile.color)};
}

// The varyings, texture units and per-fragment operations of the key (zero-filled,
// normalised); the units' samplers into texF / texD.
FragmentKey deriveFragmentKey(const PipelineState& s, const Profile& profile, const DerivedState& d,
                              const std::array<TexEnvUnit, kMaxTextureUnits>& ffUnits,
                              const FragmentOps& ops, TextureAccess<float>& texF,
                              TextureAccess<double>& texD) {
    FragmentKey key = zeroedKey();
    key.real = d.f64 ? 1 : 0;
    key.programmable = s.fragmentStage ? 1 : 0;
    key.groups = d.in.spec.groups;
    key.linear = uint16_t(d.in.spec.linear & d.in.spec.groups);
    key.projective = uint16_t(d.in.spec.projective & d.in.spec.groups);
    const uint16_t colGroups = varyingBit(Varying::Col0) | varyingBit(Varying::Col1);
    key.colorBits = (d.in.spec.groups & colGroups) ? uint8_t(profile.raster.colorBits) : 0;
    key.colorTie = key.colorBits ? profile.color.tie : raster::FixRound::NearestHalfUp;
    for (int u = 0; u < kMaxTextureUnits; ++u) {
        const PipelineState::Unit& un = s.units[size_t(u)];
        const bool used = s.fragmentStage ? bool(un.texture) : bool(ffUnits[size_t(u)].enabled);
        if (!used) continue;
        const raster::SamplerParams sp =
            raster::deriveSampler(*un.texture, un.sampler, profile.tex);
        texF.units[size_t(u)] = {un.texture.get(), sp};
        texD.units[size_t(u)] = {un.texture.get(), sp};
        if (!s.fragmentStage) {
            key.unit[u].enabled = 1;
            key.unit[u].env = un.env;
            key.unit[u].base = ffUnits[size_t(u)].base;
            key.unit[u].trilinearRgba8 = raster::trilinearRgba8FastPathApplies(sp) ? 1 : 0;
        }
    }
    if (ops.alpha.enabled) {
        key.alphaEnabled = 1;
        key.alphaFunc = ops.alpha.func;
    }
    if (ops.depth.enabled) {
        key.depthEnabled = 1;
        key.depthFunc = ops.depth.func;
        key.depthWrite = ops.depth.write;
        key.stageWritesDepth = d.in.fstage->writesDepth() ? 1 : 0;
    }
    const raster::ColorWriteParams& cw = ops.cw;
    key.cwFormat = cw.format;
    key.blend = cw.blend;
    key.eqRgb = cw.eqRgb;
    key.eqAlpha = cw.eqAlpha;
    key.srcRgb = cw.srcRgb;
    key.dstRgb = cw.dstRgb;
    key.srcAlpha = cw.srcAlpha;
    key.dstAlpha = cw.dstAlpha;
    key.colorMask = cw.colorMask;
    key.dither = cw.dither;
    key.arith8 = cw.arith8;
    key.cwTie = cw.tie;
    return key;
}

// The routine for the key: from the cache when fast paths are on, else the generic routine.
Routine lookUpRoutine(RoutineCache& cache, const FragmentKey& key, bool fastPaths,
                      PipelineCounters& counters) {
    if (!fastPaths) return chooseRoutine(key, false);
    ++counters.routineLookups;
    auto it = cache.find(key);
    if (it == cache.end()) {
        ++counters.routineMisses;
        it = cache.emplace(key, chooseRoutine(key, true)).first;
    }
    return it->second;
}

// The parts of the draw context both precisions share: the framebuffer, the varying slots
// in ascending group order, the stage and the per-fragment operations.
template <class Real>
void setUpContext(DrawContext<Real>& ctx, raster::Framebuffer& fb, const DerivedState& d,
                  const FragmentOps& ops) {
    ctx = DrawContext<Real>{};
    ctx.fb = &fb;
    ctx.bits = d.in.rs.subpixelBits;
    ctx.nslots = 0;
    for (int g = 0; g < kVaryingGroups; ++g) {
        if (!(d.key.groups & (1u << g))) continue;
        const int j = ctx.nslots++;
        ctx.slotGroup[j] = g;
        ctx.slotLinear[j] = (d.key.linear >> g) & 1u;
        ctx.slotProjective[j] = (d.key.projective >> g) & 1u;
        ctx.slotQuant[j] = g <= 1 ? d.key.colorBits : 0;
    }
    ctx.colorTie = d.key.colorTie;
    ctx.stage = d.in.fstage;
    ctx.stageWritesDepth = d.in.fstage->writesDepth();
    ctx.alpha = ops.alpha;
    ctx.depth = ops.depth;
    ctx.cw = ops.cw;
}

}  // namespace

void Device::derive() {
    DerivedState& d = impl_->derived;
    ++counters_.derivations;
    d.in.profile = &profile_;
    if (dirty_ & kDirtyRaster) deriveRaster(state_, profile_, fb_, d.in);
    const std::array<TexEnvUnit, kMaxTextureUnits> ffUnits = fixedFunctionUnits(state_);
    if (dirty_ & kDirtyFragment) selectFragmentStage(state_, ffUnits, d);
    if (dirty_ & (kDirtyVertex | kDirtyFragment)) selectVertexStage(state_, profile_, d);
    if (dirty_ & kDirtyFragment) deriveFragment(ffUnits);
    dirty_ = 0;
}

void Device::deriveFragment(const std::array<TexEnvUnit, kMaxTextureUnits>& ffUnits) {
    DerivedState& d = impl_->derived;
    const FragmentOps ops = deriveFragmentOps(state_, profile_, fb_);
    d.f64 = profile_.raster.interp == Precision::Binary64;
    TextureAccess<float> texF;
    TextureAccess<double> texD;
    d.key = deriveFragmentKey(state_, profile_, d, ffUnits, ops, texF, texD);
    const Routine chosen = lookUpRoutine(impl_->cache, d.key, fastPaths_, counters_);
    const bool useFused =
        !d.f64 && chosen.f32Fused && d.in.rs.subpixelBits <= device_detail::kFusedMaxSubpixelBits;
    d.routineName = useFused ? chosen.fusedName : chosen.name;
    const Routine generic = genericRoutine();
    if (d.f64) {
        DrawContext<double>& ctx = d.ctxD;
        setUpContext(ctx, fb_, d, ops);
        ctx.tex = texD;
        ctx.tex.setGeneric(!fastPaths_);
        ctx.compactLanes = fastPaths_ && d.in.fstage->lanesIndependent(ctx.tex);
        d.routineD = chosen.f64 ? chosen.f64 : generic.f64;
        if (ctx.compactLanes && d.routineD == generic.f64) d.routineName = "generic:compact";
        ctx.write = fastPaths_ ? raster::chooseColorWrite<double>(ops.cw)
                               : &raster::writeColorQuadGeneric<double>;
        return;
    }
    DrawContext<float>& ctx = d.ctxF;
    setUpContext(ctx, fb_, d, ops);
    ctx.tex = texF;
    ctx.tex.setGeneric(!fastPaths_);
    ctx.compactLanes = fastPaths_ && d.in.fstage->lanesIndependent(ctx.tex);
    d.routineF = useFused ? chosen.f32Fused : chosen.f32;
    if (ctx.compactLanes && d.routineF == generic.f32) d.routineName = "generic:compact";
    ctx.write = fastPaths_ ? raster::chooseColorWrite<float>(ops.cw)
                           : &raster::writeColorQuadGeneric<float>;
    ctx.inlineOver8 = fastPaths_ && isOver8(d.key);
}

}  // namespace tetrast::pipeline
