// The generic fragment-program interpreter: the specification the compiled routine
// (compiler.cpp, kernels.cpp, routine.h) reproduces bit for bit.  Each instruction fetches
// its sources in full (swizzle, negation), computes all four result components in binary64
// from them (one function per opcode family) and rounds the written ones once into the
// register format (arithmetic: pipeline/fragment_program.h).
#include <algorithm>
#include <cstring>

#include "pipeline/fp_math.h"
#include "pipeline/fragment_program/internal.h"

namespace tetrast::pipeline::fprog {

using namespace tetrast::raster;

namespace {

// res[c][l] = f(c, l) for every component c and lane l.
template <class F>
inline void each(int n, double res[4][kLanes], F f) {
    for (int c = 0; c < 4; ++c)
        for (int l = 0; l < n; ++l) res[c][l] = f(c, l);
}

// res[c][l] = f(l) for every component c: a scalar result replicated.
template <class F>
inline void scalar(int n, double res[4][kLanes], F f) {
    for (int l = 0; l < n; ++l) res[0][l] = res[1][l] = res[2][l] = res[3][l] = f(l);
}

}  // namespace

template <class Real, FpArith A>
void Interpreter<Real, A>::fetch(const VpSrc& s, double dst[4][kLanes]) const {
    for (int c = 0; c < 4; ++c) {
        const uint8_t sel = s.swizzle[c];
        double* d = dst[c];
        if (sel == kSelZero || sel == kSelOne) {
            std::fill_n(d, n, sel == kSelOne ? 1.0 : 0.0);
        } else if (s.file == VpFile::Temp) {
            std::memcpy(d, lanePtr(r.temp, s.index, sel), sizeof(double) * size_t(n));
        } else if (s.file == VpFile::Attrib) {
            std::memcpy(d, lanePtr(r.attrib, s.index, sel), sizeof(double) * size_t(n));
        } else {
            std::fill_n(d, n, table[size_t(s.index) * 4 + sel]);
        }
        if ((s.negate >> c) & 1)
            for (int l = 0; l < n; ++l) d[l] = -d[l];
    }
}

// Texture lookup of one instruction over all lanes; res receives texel values.
template <class Real, FpArith A>
void Interpreter<Real, A>::texture(const FpInstruction& ins, double s[4][kLanes],
                                   double res[4][kLanes]) const {
    const auto& unit = tex.units[ins.unit];
    const bool complete = unit.texture && unit.texture->target() == ins.target;
    // Texels expand as a fragment program sees them (HILO → (hi, lo, 1, 1);
    // raster/texture.h), whatever consumer the device derived the unit for.
    SamplerParams p = unit.params;
    p.consumer = raster::TexConsumer::FragmentProgram;
    for (int q = 0; q * 4 < n; ++q) {
        const int b = q * 4;
        if (!complete) {
            for (int k = 0; k < 4; ++k) {
                res[0][b + k] = res[1][b + k] = res[2][b + k] = 0.0;
                res[3][b + k] = 1.0;
            }
            continue;
        }
        QuadCoords<Real> qc;
        for (int k = 0; k < 4; ++k) {
            double x = s[0][b + k], y = s[1][b + k], z = s[2][b + k];
            if (ins.op == FpOpcode::TXP) {
                const double w = s[3][b + k];
                x = roundTo<A>(x / w);
                y = roundTo<A>(y / w);
                z = roundTo<A>(z / w);
            }
            qc.s[k] = static_cast<Real>(x);
            qc.t[k] = static_cast<Real>(y);
            qc.r[k] = static_cast<Real>(z);
        }
        QuadColor<Real> out;
        if (ins.op == FpOpcode::TXB && p.minLinear != p.magLinear) {
            // λ' = log2 ρ + bias: magnify iff ρ² ≤ (2^(c − bias))², per fragment.
            const double rho2 = quadRho2<Real>(p, qc);
            for (int k = 0; k < 4; ++k) {
                double bias = s[3][b + k];
                bias = bias > kFpMaxLodBias ? kFpMaxLodBias
                                            : (bias < -kFpMaxLodBias ? -kFpMaxLodBias : bias);
                if (bias != bias) bias = 0.0;
                const double limit = exp2F64(2.0 * (double(p.magMinSwitch) - bias));
                const bool magnify = !(rho2 > limit);
                const auto v = sampleGeneric<Real>(p, *unit.texture, qc.s[k], qc.t[k], qc.r[k],
                                                   magnify ? p.magLinear != 0 : p.minLinear != 0);
                out.r[k] = v[0];
                out.g[k] = v[1];
                out.b[k] = v[2];
                out.a[k] = v[3];
            }
        } else if (tex.generic) {
            tex.sample(ins.unit, qc, out, 0xF, raster::TexConsumer::FragmentProgram);
        } else {
            // What tex.sample does off the generic routine, without copying the unit's
            // sampler for every quad.
            raster::sampleQuad<Real>(p, *unit.texture, qc, out, 0xF);
        }
        for (int k = 0; k < 4; ++k) {
            res[0][b + k] = static_cast<double>(out.r[k]);
            res[1][b + k] = static_cast<double>(out.g[k]);
            res[2][b + k] = static_cast<double>(out.b[k]);
            res[3][b + k] = static_cast<double>(out.a[k]);
        }
    }
}

// The component-wise opcodes: result component c from component c of each source.
template <class Real, FpArith A>
void Interpreter<Real, A>::componentWise(FpOpcode op, double s[3][4][kLanes],
                                         double res[4][kLanes]) const {
    switch (op) {
        case FpOpcode::MOV:
        case FpOpcode::SWZ:
            each(n, res, [&](int c, int l) { return s[0][c][l]; });
            break;
        case FpOpcode::ABS:
            each(n, res, [&](int c, int l) { return absBits(s[0][c][l]); });
            break;
        case FpOpcode::ADD:
            each(n, res, [&](int c, int l) { return s[0][c][l] + s[1][c][l]; });
            break;
        case FpOpcode::SUB:
            each(n, res, [&](int c, int l) { return s[0][c][l] - s[1][c][l]; });
            break;
        case FpOpcode::MUL:
            each(n, res, [&](int c, int l) { return s[0][c][l] * s[1][c][l]; });
            break;
        case FpOpcode::MAD:
            each(n, res, [&](int c, int l) {
                return madOp<A>(prog.mad, s[0][c][l], s[1][c][l], s[2][c][l]);
            });
            break;
        case FpOpcode::LRP:
            each(n, res, [&](int c, int l) {
                const double a = s[0][c][l];
                return a * s[1][c][l] + (1.0 - a) * s[2][c][l];
            });
            break;
        case FpOpcode::CMP:
            each(n, res, [&](int c, int l) { return s[0][c][l] < 0.0 ? s[1][c][l] : s[2][c][l]; });
            break;
        case FpOpcode::MIN:
            each(n, res,
                 [&](int c, int l) { return s[0][c][l] > s[1][c][l] ? s[1][c][l] : s[0][c][l]; });
            break;
        case FpOpcode::MAX:
            each(n, res,
                 [&](int c, int l) { return s[0][c][l] > s[1][c][l] ? s[0][c][l] : s[1][c][l]; });
            break;
        case FpOpcode::SLT:
            each(n, res, [&](int c, int l) { return s[0][c][l] < s[1][c][l] ? 1.0 : 0.0; });
            break;
        case FpOpcode::SGE:
            each(n, res, [&](int c, int l) { return s[0][c][l] >= s[1][c][l] ? 1.0 : 0.0; });
            break;
        case FpOpcode::FLR:
            each(n, res, [&](int c, int l) { return floorF64(s[0][c][l]); });
            break;
        case FpOpcode::FRC:
            each(n, res, [&](int c, int l) {
                const double x = s[0][c][l];
                return prog.frc == FpFrc::BelowOne ? frcBelowOne<A>(x) : x - floorF64(x);
            });
            break;
        default:
            break;
    }
}

// The opcodes with one scalar result replicated into all four components: the dot products
// (summed left to right) and the transcendentals of source component x.
template <class Real, FpArith A>
void Interpreter<Real, A>::scalarResult(FpOpcode op, double s[3][4][kLanes],
                                        double res[4][kLanes]) const {
    switch (op) {
        case FpOpcode::DP3:
        case FpOpcode::DP4:
        case FpOpcode::DPH:
            scalar(n, res, [&](int l) {
                return dotOp<A>(prog.mad, op, s[0][0][l], s[0][1][l], s[0][2][l], s[0][3][l],
                                s[1][0][l], s[1][1][l], s[1][2][l], s[1][3][l]);
            });
            break;
        case FpOpcode::RCP:
            scalar(n, res, [&](int l) { return fpRcp(s[0][0][l]); });
            break;
        case FpOpcode::RSQ:
            scalar(n, res, [&](int l) { return fpRsq(s[0][0][l]); });
            break;
        case FpOpcode::EX2:
            scalar(n, res, [&](int l) { return fpEx2(s[0][0][l]); });
            break;
        case FpOpcode::LG2:
            scalar(n, res, [&](int l) { return fpLg2(s[0][0][l]); });
            break;
        case FpOpcode::POW:
            scalar(n, res, [&](int l) { return fpPow(s[0][0][l], s[1][0][l]); });
            break;
        case FpOpcode::SIN:
            scalar(n, res, [&](int l) { return fpSin(s[0][0][l]); });
            break;
        case FpOpcode::COS:
            scalar(n, res, [&](int l) { return fpCos(s[0][0][l]); });
            break;
        default:
            break;
    }
}

// DST: (1, a.y·b.y, a.z, b.w).
template <class Real, FpArith A>
void Interpreter<Real, A>::dst(double s[3][4][kLanes], double res[4][kLanes]) const {
    for (int l = 0; l < n; ++l) {
        res[0][l] = 1.0;
        res[1][l] = s[0][1][l] * s[1][1][l];
        res[2][l] = s[0][2][l];
        res[3][l] = s[1][3][l];
    }
}

// XPD: the cross product of a.xyz and b.xyz (w is not computed).
template <class Real, FpArith A>
void Interpreter<Real, A>::xpd(double s[3][4][kLanes], double res[4][kLanes]) const {
    for (int l = 0; l < n; ++l) {
        auto a = [&](int c) { return s[0][c][l]; };
        auto b = [&](int c) { return s[1][c][l]; };
        res[0][l] = a(1) * b(2) - a(2) * b(1);
        res[1][l] = a(2) * b(0) - a(0) * b(2);
        res[2][l] = a(0) * b(1) - a(1) * b(0);
    }
}

// LIT: (1, max(x, 0), x > 0 ? max(y, 0)^w : 0, 1), w clamped to ±(128 − 1/256), 0^0 = 1.
template <class Real, FpArith A>
void Interpreter<Real, A>::lit(double s[3][4][kLanes], double res[4][kLanes]) const {
    for (int l = 0; l < n; ++l) {
        constexpr double kLimit = 127.99609375;  // 128 − 1/256
        const double x = s[0][0][l] > 0.0 ? s[0][0][l] : 0.0;
        const double y = s[0][1][l] > 0.0 ? s[0][1][l] : 0.0;
        double w = s[0][3][l];
        w = w < -kLimit ? -kLimit : (w > kLimit ? kLimit : w);
        res[0][l] = 1.0;
        res[1][l] = x;
        res[2][l] = x > 0.0 ? (w == 0.0 ? 1.0 : fpPow(y, w)) : 0.0;
        res[3][l] = 1.0;
    }
}

// SCS: (cos x, sin x) in x and y (z and w are not computed).
template <class Real, FpArith A>
void Interpreter<Real, A>::scs(double s[3][4][kLanes], double res[4][kLanes]) const {
    for (int l = 0; l < n; ++l) fpSinCos(s[0][0][l], res[1][l], res[0][l]);
}

// KIL: the lanes with a negative component of the source.
template <class Real, FpArith A>
uint64_t Interpreter<Real, A>::kil(double s[4][kLanes]) const {
    uint64_t kill = 0;
    for (int l = 0; l < n; ++l)
        if (s[0][l] < 0.0 || s[1][l] < 0.0 || s[2][l] < 0.0 || s[3][l] < 0.0)
            kill |= uint64_t{1} << l;
    return kill;
}

// The components of `mask` of res into the destination register, rounded into the register
// format (and saturated under _SAT).
template <class Real, FpArith A>
void Interpreter<Real, A>::write(const FpInstruction& ins, uint8_t mask,
                                 double res[4][kLanes]) const {
    double* dstBase = ins.dst.file == VpFile::Temp ? r.temp : r.out;
    for (int c = 0; c < 4; ++c) {
        if (((mask >> c) & 1) == 0) continue;
        double* d = lanePtr(dstBase, ins.dst.index, c);
        if (ins.saturate) {
            for (int l = 0; l < n; ++l) d[l] = saturate(roundTo<A>(res[c][l]));
        } else {
            for (int l = 0; l < n; ++l) d[l] = roundTo<A>(res[c][l]);
        }
    }
}

template <class Real, FpArith A>
void Interpreter<Real, A>::step(const FpInstruction& ins, double s[3][4][kLanes],
                                double res[4][kLanes], uint64_t& kill) const {
    for (int i = 0; i < ins.srcCount; ++i) fetch(ins.src[i], s[i]);
    uint8_t mask = ins.dst.mask;
    if (isComponentWise(ins.op)) {
        componentWise(ins.op, s, res);
    } else if (isScalarFunction(ins.op) || isDotProduct(ins.op)) {
        scalarResult(ins.op, s, res);
    } else {
        switch (ins.op) {
            case FpOpcode::DST:
                dst(s, res);
                break;
            case FpOpcode::XPD:
                xpd(s, res);
                mask &= 0x7;  // w undefined: the destination keeps its w
                break;
            case FpOpcode::LIT:
                lit(s, res);
                break;
            case FpOpcode::SCS:
                scs(s, res);
                mask &= 0x3;  // z, w undefined: the destination keeps them
                break;
            case FpOpcode::TEX:
            case FpOpcode::TXP:
            case FpOpcode::TXB:
                texture(ins, s[0], res);
                break;
            case FpOpcode::KIL:
                kill |= kil(s[0]);
                return;
            default:
                break;
        }
    }
    write(ins, mask, res);
}

template <class Real, FpArith A>
uint64_t Interpreter<Real, A>::execute() const {
    double s[3][4][kLanes];
    double res[4][kLanes];
    uint64_t kill = 0;
    for (const FpInstruction& ins : prog.code) step(ins, s, res, kill);
    return kill;
}

#define TETRAST_FP_INTERPRETER(Real, A) template struct Interpreter<Real, A>;
TETRAST_FP_INSTANCES(TETRAST_FP_INTERPRETER)
#undef TETRAST_FP_INTERPRETER

}  // namespace tetrast::pipeline::fprog
