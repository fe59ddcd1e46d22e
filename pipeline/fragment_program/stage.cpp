// The fragment-program stage: program objects and environment, the parameter table rounded
// into the register format, the per-thread register file, and the passes over batches of
// quads (run) or packed lanes (runLanes) through the compiled routine (routine.h) or, for
// the device's generic routine, the generic interpreter (interpreter.cpp).
#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "pipeline/fragment_program/internal.h"
#include "pipeline/fragment_program/routine.h"

namespace tetrast::pipeline {

using namespace tetrast::raster;
using namespace tetrast::pipeline::fprog;

FragmentProgram::FragmentProgram(DecodedFragmentProgram decoded)
    : decoded_(std::make_shared<const DecodedFragmentProgram>(std::move(decoded))),
      locals_(kFpMaxEnv, VpVec4{}) {}

void FragmentProgram::setLocal(int index, const VpVec4& v) {
    if (index < 0 || index >= kFpMaxEnv)
        throw InputError(
            fmt::format("program.local[{}] out of range (0..{})", index, kFpMaxEnv - 1));
    locals_[static_cast<size_t>(index)] = v;
}

void FpEnvironment::set(int index, const VpVec4& v) {
    if (index < 0 || index >= kFpMaxEnv)
        throw InputError(fmt::format("program.env[{}] out of range (0..{})", index, kFpMaxEnv - 1));
    env_[static_cast<size_t>(index)] = v;
}

namespace {

// The stage's copy of the decoded program, with the arithmetic its knobs choose.
std::shared_ptr<const DecodedFragmentProgram> boundCopy(const DecodedFragmentProgram& d,
                                                        const FragmentKnobs& knobs) {
    auto copy = std::make_shared<DecodedFragmentProgram>(d);
    copy->mad = knobs.mad;
    copy->frc = knobs.frc;
    return copy;
}

double roundAny(FpArith a, double x) {
    return withArith(a, [x](auto A) { return roundTo<decltype(A)::value>(x); });
}

// Per-thread register file, grown on a thread's first call only.
thread_local Scratch tScratch;

// The lane array of a micro-op reference (bank, offset) in this thread's register file.
inline const double* laneAt(const Scratch& r, const FpCompiledProgram& cp, uint32_t ref) {
    const double* base[5] = {r.attrib, r.temp, r.out, cp.constLanes.data(), r.aux};
    return base[ref >> kBankShift] + (ref & kOffsetMask);
}

// result.color component c's lanes after a pass (the compiled routine may leave them in the
// register they were copied from).
inline const double* colorLanes(const Scratch& r, const FpCompiledProgram* compiled, int c) {
    return compiled ? laneAt(r, *compiled, compiled->colorRef[size_t(c)])
                    : lanePtr(r.out, kFpOutColor, c);
}

// One pass of the program over nq quads of lanes (≤ kQuadBatch): src(a, c, q) gives the four
// lanes of attribute a, component c of quad q; emit(r, kill) takes the outputs.
// compiled == nullptr: the generic interpreter (`step` per instruction, every attribute
// component loaded); else the compiled routine.
template <class Real, FpArith A, class Src, class Emit>
void runPass(const DecodedFragmentProgram& prog, const FpCompiledProgram* compiled,
             const std::vector<double>& table, size_t nq, const TextureAccess<Real>& tex,
             const Src& src, const Emit& emit) {
    Scratch& r = tScratch;
    r.ensure(prog.tempsUsed, compiled ? compiled->auxSlots : 0);
    const int n = static_cast<int>(nq * 4);
    for (int a = 0; a < kFpAttribs; ++a) {
        if (((prog.attribsRead >> a) & 1) == 0) continue;
        const uint8_t comps = compiled ? compiled->attribComps[size_t(a)] : 0xF;
        for (int c = 0; c < 4; ++c) {
            if (((comps >> c) & 1) == 0) continue;
            double* d = lanePtr(r.attrib, a, c);
            for (size_t q = 0; q < nq; ++q) loadQuad<Real, A>(src(a, c, q), d + q * 4);
        }
    }
    for (int t = 0; t < prog.tempsUsed; ++t) {
        const uint8_t zero = compiled ? compiled->tempZero[size_t(t)] : 0xF;
        for (int c = 0; c < 4; ++c)
            if ((zero >> c) & 1) std::fill_n(lanePtr(r.temp, t, c), n, 0.0);
    }
    const uint8_t colorFill = compiled ? uint8_t(~compiled->colorWritten & 0xF) : 0xF;
    for (int c = 0; c < 4; ++c)
        if ((colorFill >> c) & 1)
            std::fill_n(lanePtr(r.out, kFpOutColor, c), n, c == 3 ? 1.0 : 0.0);
    if (prog.writesDepth) {
        double* dz = lanePtr(r.out, kFpOutDepth, 2);
        for (size_t q = 0; q < nq; ++q)
            for (int k = 0; k < 4; ++k)
                dz[q * 4 + size_t(k)] = static_cast<double>(src(kFpAttribPosition, 2, q)[k]);
    }
    const Interpreter<Real, A> in{prog, table, tex, r, n};
    const uint64_t kill = compiled ? executeCompiled(in, *compiled) : in.execute();
    emit(r, kill);
}

template <class Real, FpArith A>
void runBatch(const DecodedFragmentProgram& prog, const FpCompiledProgram* compiled,
              const std::vector<double>& table, std::span<const FragmentQuad<Real>> quads,
              const TextureAccess<Real>& tex, std::span<FragmentResult<Real>> results) {
    for (size_t q0 = 0; q0 < quads.size(); q0 += kQuadBatch) {
        const size_t nq = std::min<size_t>(kQuadBatch, quads.size() - q0);
        auto src = [&](int a, int c, size_t q) -> const Real* {
            const FragmentQuad<Real>& fq = quads[q0 + q];
            return a == kFpAttribPosition ? fq.pos[c] : fq.v[a][c];
        };
        auto emit = [&](const Scratch& r, uint64_t kill) {
            for (size_t q = 0; q < nq; ++q) {
                FragmentResult<Real>& res = results[q0 + q];
                Real* col[4] = {res.color.r, res.color.g, res.color.b, res.color.a};
                for (int c = 0; c < 4; ++c) {
                    const double* s = colorLanes(r, compiled, c);
                    for (int k = 0; k < 4; ++k) col[c][k] = static_cast<Real>(s[q * 4 + size_t(k)]);
                }
                if (prog.writesDepth) {
                    const double* dz = lanePtr(r.out, kFpOutDepth, 2);
                    for (int k = 0; k < 4; ++k)
                        res.depth[k] = static_cast<Real>(saturate(dz[q * 4 + size_t(k)]));
                }
                res.kill = static_cast<uint32_t>((kill >> (q * 4)) & 0xF);
            }
        };
        runPass<Real, A>(prog, compiled, table, nq, tex, src, emit);
    }
}

// The same on packed lanes (FragmentStage::runLanes): one pass, no quad records.
template <class Real, FpArith A>
void runLaneBatch(const DecodedFragmentProgram& prog, const FpCompiledProgram* compiled,
                  const std::vector<double>& table, const FragmentLanes<Real>& in,
                  const TextureAccess<Real>& tex, LaneResults<Real>& out) {
    const size_t nq = size_t(in.n) / 4;
    auto src = [&](int a, int c, size_t q) -> const Real* {
        return (a == kFpAttribPosition ? in.pos[c] : in.v[a][c]) + q * 4;
    };
    auto emit = [&](const Scratch& r, uint64_t kill) {
        for (int c = 0; c < 4; ++c) {
            const double* s = colorLanes(r, compiled, c);
            for (int l = 0; l < in.n; ++l) out.color[c][l] = static_cast<Real>(s[l]);
        }
        if (prog.writesDepth) {
            const double* dz = lanePtr(r.out, kFpOutDepth, 2);
            for (int l = 0; l < in.n; ++l) out.depth[l] = static_cast<Real>(saturate(dz[l]));
        }
        out.kill = kill;
    };
    runPass<Real, A>(prog, compiled, table, nq, tex, src, emit);
}

}  // namespace

FragmentProgramStage::FragmentProgramStage(const FragmentProgram& program, const FpEnvironment& env,
                                           const FragmentKnobs& knobs,
                                           const VpMatrixState& matrices,
                                           const VpStateVectors& stateVectors)
    : decoded_(boundCopy(program.decoded(), knobs)),
      arith_(program.decoded().hint == FpPrecisionHint::Fastest ? knobs.fastest : knobs.arith) {
    const DecodedFragmentProgram& d = *decoded_;
    table_.assign(d.params.size() * 4, 0.0);
    for (size_t i = 0; i < d.params.size(); ++i) {
        const VpParamBinding& b = d.params[i];
        VpVec4 v{};
        switch (b.kind) {
            case VpParamBinding::Kind::Constant:
                v = b.value;
                break;
            case VpParamBinding::Kind::Env:
                v = env.all()[b.index];
                break;
            case VpParamBinding::Kind::Local:
                v = program.locals()[b.index];
                break;
            case VpParamBinding::Kind::MatrixRow:
                v = matrices.get(b.matrix, b.index, b.transform)[b.row];
                break;
            case VpParamBinding::Kind::StateVector: {
                const auto it = stateVectors.find(b.stateKey);
                if (it == stateVectors.end())
                    TETRAST_UNSUPPORTED(b.stateKey + " (the device did not supply this state)");
                v = it->second;
                break;
            }
        }
        for (size_t c = 0; c < 4; ++c) table_[i * 4 + c] = roundAny(arith_, v[c]);
    }
    compiled_ = compileProgram(d, table_, arith_);
}

FragmentProgramStage::~FragmentProgramStage() = default;

VaryingSpec FragmentProgramStage::inputs() const {
    VaryingSpec s;
    s.groups = uint16_t(decoded_->attribsRead & ((1u << kVaryingGroups) - 1));
    s.linear = 0;      // perspective-correct (GL eq. 3.6)
    s.projective = 0;  // fragment.texcoord is (s, t, r, q); TXP divides
    return s;
}

template <class Real>
void FragmentProgramStage::runT(std::span<const FragmentQuad<Real>> quads,
                                const TextureAccess<Real>& tex,
                                std::span<FragmentResult<Real>> results) const {
    // The device's generic routine (fast paths off) runs the generic interpreter too.
    const FpCompiledProgram* cp = tex.generic ? nullptr : compiled_.get();
    withArith(arith_, [&](auto A) {
        runBatch<Real, decltype(A)::value>(*decoded_, cp, table_, quads, tex, results);
    });
}

void FragmentProgramStage::run(std::span<const FragmentQuad<float>> quads,
                               const TextureAccess<float>& tex,
                               std::span<FragmentResult<float>> results) const {
    runT<float>(quads, tex, results);
}

void FragmentProgramStage::run(std::span<const FragmentQuad<double>> quads,
                               const TextureAccess<double>& tex,
                               std::span<FragmentResult<double>> results) const {
    runT<double>(quads, tex, results);
}

template <class Real>
void FragmentProgramStage::runLanesT(const FragmentLanes<Real>& in, const TextureAccess<Real>& tex,
                                     LaneResults<Real>& out) const {
    const FpCompiledProgram* cp = tex.generic ? nullptr : compiled_.get();
    withArith(arith_, [&](auto A) {
        runLaneBatch<Real, decltype(A)::value>(*decoded_, cp, table_, in, tex, out);
    });
}

void FragmentProgramStage::runLanes(const FragmentLanes<float>& in, const TextureAccess<float>& tex,
                                    LaneResults<float>& out) const {
    runLanesT<float>(in, tex, out);
}

void FragmentProgramStage::runLanes(const FragmentLanes<double>& in,
                                    const TextureAccess<double>& tex,
                                    LaneResults<double>& out) const {
    runLanesT<double>(in, tex, out);
}

namespace {
template <class Real>
FpOneResult runOnce(const FragmentProgramStage& stage,
                    const std::array<VpVec4, kFpAttribs>& attribs, const TextureAccess<Real>& tex) {
    FragmentQuad<Real> q{};
    q.mask = 0xF;
    for (int k = 0; k < 4; ++k) {
        for (int c = 0; c < 4; ++c) {
            q.pos[c][k] = static_cast<Real>(attribs[kFpAttribPosition][size_t(c)]);
            for (int g = 0; g < kVaryingGroups; ++g)
                q.v[g][c][k] = static_cast<Real>(attribs[size_t(g)][size_t(c)]);
        }
    }
    FragmentResult<Real> r{};
    stage.run(std::span<const FragmentQuad<Real>>(&q, 1), tex,
              std::span<FragmentResult<Real>>(&r, 1));
    FpOneResult out;
    out.color = {static_cast<double>(r.color.r[0]), static_cast<double>(r.color.g[0]),
                 static_cast<double>(r.color.b[0]), static_cast<double>(r.color.a[0])};
    out.depth =
        stage.writesDepth() ? static_cast<double>(r.depth[0]) : static_cast<double>(q.pos[2][0]);
    out.killed = (r.kill & 1u) != 0;
    return out;
}
}  // namespace

FpOneResult runFragmentOnce(const FragmentProgramStage& stage,
                            const std::array<VpVec4, kFpAttribs>& attribs,
                            const TextureAccess<double>& tex) {
    return runOnce<double>(stage, attribs, tex);
}

FpOneResult runFragmentOnce(const FragmentProgramStage& stage,
                            const std::array<VpVec4, kFpAttribs>& attribs,
                            const TextureAccess<float>& tex) {
    return runOnce<float>(stage, attribs, tex);
}

}  // namespace tetrast::pipeline
