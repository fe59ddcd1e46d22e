// The micro-op kernels of the compiled routine (see MicroOp in internal.h): one function per
// (register format, opcode, _SAT) over the lanes of one lane array, computing what `step`
// computes for one component, bit for bit.
#include <cstring>
#include <iterator>

#include "pipeline/fp_math.h"
#include "pipeline/fragment_program/internal.h"

namespace tetrast::pipeline::fprog {

using namespace tetrast::raster;

namespace {

// t[l] = fpRsq(x[l]) for n lanes (n a multiple of 2), two lanes per SSE2 operation.
inline void rsqLanes(int n, const double* x, double* t) {
#if defined(__SSE2__)
    const __m128d one = _mm_set1_pd(1.0);
    const __m128d absMask = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll));
    for (int l = 0; l < n; l += 2) {
        const __m128d v = _mm_loadu_pd(x + l);
        const __m128d r = _mm_div_pd(one, _mm_sqrt_pd(_mm_and_pd(v, absMask)));
        const __m128d nan = _mm_cmpunord_pd(v, v);  // NaN stays as is
        _mm_storeu_pd(t + l, _mm_or_pd(_mm_and_pd(nan, v), _mm_andnot_pd(nan, r)));
    }
#else
    for (int l = 0; l < n; ++l) t[l] = fpRsq(x[l]);
#endif
}

// ---- micro-op kernels (see MicroOp) --------------------------------------------------------
template <FpArith A, bool Sat, class F>
inline void lanesTo(double* d, int n, F f) {
    for (int l = 0; l < n; ++l) {
        const double x = roundTo<A>(f(l));
        d[l] = Sat ? saturate(x) : x;
    }
}

#if defined(__SSE2__)
// lanesTo for binary32 on packed doubles: f(l) gives the binary64 results of lanes l and
// l + 1 (the same operations as the scalar lambdas), four lanes per iteration rounded by
// roundF32FlushPd4 (= roundTo<Binary32> lane by lane) and saturated by saturatePd
// (= saturate).  n is a multiple of 4 (whole quads); d may be a source (lanes are read
// before they are written).
template <bool Sat, class F>
inline void lanesTo32(double* d, int n, F f) {
    for (int l = 0; l < n; l += 4) {
        __m128d v0 = f(l), v1 = f(l + 2);
        roundF32FlushPd4(v0, v1);
        if constexpr (Sat) {
            v0 = saturatePd(v0);
            v1 = saturatePd(v1);
        }
        _mm_storeu_pd(d + l, v0);
        _mm_storeu_pd(d + l + 2, v1);
    }
}

// The component-wise opcodes with a packed form (all of them).
template <FpOpcode Op>
constexpr bool kPackedComp = isComponentWise(Op);

// compKernel's operation on lanes l, l + 1.  MIN = x > y ? y : x is minpd(y, x) (minpd(a, b)
// = a < b ? a : b), MAX = x > y ? x : y is maxpd(x, y): the same operand for NaN and ±0.
// SLT / SGE: cmpltpd / cmpgepd are false for NaN, as < and >=.
template <FpOpcode Op>
inline __m128d packedComp(const double* x, const double* y, const double* z, int l) {
    const __m128d a = _mm_loadu_pd(x + l);
    if constexpr (Op == FpOpcode::MOV || Op == FpOpcode::SWZ) {
        return a;
    } else if constexpr (Op == FpOpcode::FLR) {
        return floorPd(a);  // floorF64
    } else if constexpr (Op == FpOpcode::FRC) {
        // frcBelowOne: minpd(bound, v) = bound < v ? bound : v keeps a NaN v
        return _mm_min_pd(_mm_set1_pd(kBelowOne<FpArith::Binary32>), _mm_sub_pd(a, floorPd(a)));
    } else if constexpr (Op == FpOpcode::ABS) {
        return _mm_and_pd(a, _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll)));
    } else {
        const __m128d b = _mm_loadu_pd(y + l);
        if constexpr (Op == FpOpcode::ADD) {
            return _mm_add_pd(a, b);
        } else if constexpr (Op == FpOpcode::SUB) {
            return _mm_sub_pd(a, b);
        } else if constexpr (Op == FpOpcode::MUL) {
            return _mm_mul_pd(a, b);
        } else if constexpr (Op == FpOpcode::MAD) {  // madOp, separate
            return _mm_add_pd(roundF32FlushPd(_mm_mul_pd(a, b)), _mm_loadu_pd(z + l));
        } else if constexpr (Op == FpOpcode::LRP) {
            return _mm_add_pd(_mm_mul_pd(a, b),
                              _mm_mul_pd(_mm_sub_pd(_mm_set1_pd(1.0), a), _mm_loadu_pd(z + l)));
        } else if constexpr (Op == FpOpcode::CMP) {
            const __m128d neg = _mm_cmplt_pd(a, _mm_setzero_pd());
            return _mm_or_pd(_mm_and_pd(neg, b), _mm_andnot_pd(neg, _mm_loadu_pd(z + l)));
        } else if constexpr (Op == FpOpcode::MIN) {
            return _mm_min_pd(b, a);
        } else if constexpr (Op == FpOpcode::MAX) {
            return _mm_max_pd(a, b);
        } else if constexpr (Op == FpOpcode::SLT) {
            return _mm_and_pd(_mm_cmplt_pd(a, b), _mm_set1_pd(1.0));
        } else {
            static_assert(Op == FpOpcode::SGE);
            return _mm_and_pd(_mm_cmpge_pd(a, b), _mm_set1_pd(1.0));
        }
    }
}
#endif

// One component of a component-wise opcode: d[l] = round(op(x[l], y[l], z[l])); the same
// binary64 operations as `step`.  d may be one of the sources (lane l is read before it is
// written).
template <FpArith A, FpOpcode Op, bool Sat>
void compKernel(const MicroOp& m, const Banks& b, int n) {
    double* d = wr(b, m.dst);
    const double* x = rd(b, m.src[0]);
    const double* y = rd(b, m.src[1]);
    const double* z = rd(b, m.src[2]);
#if defined(__SSE2__)
    if constexpr (A == FpArith::Binary32 && kPackedComp<Op>) {
        lanesTo32<Sat>(d, n, [&](int l) { return packedComp<Op>(x, y, z, l); });
        return;
    }
#endif
    if constexpr (Op == FpOpcode::MOV || Op == FpOpcode::SWZ) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l]; });
    } else if constexpr (Op == FpOpcode::ABS) {
        lanesTo<A, Sat>(d, n, [&](int l) { return absBits(x[l]); });
    } else if constexpr (Op == FpOpcode::ADD) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] + y[l]; });
    } else if constexpr (Op == FpOpcode::SUB) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] - y[l]; });
    } else if constexpr (Op == FpOpcode::MUL) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] * y[l]; });
    } else if constexpr (Op == FpOpcode::MAD) {
        lanesTo<A, Sat>(d, n, [&](int l) { return madOp<A>(FpMad::Separate, x[l], y[l], z[l]); });
    } else if constexpr (Op == FpOpcode::LRP) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] * y[l] + (1.0 - x[l]) * z[l]; });
    } else if constexpr (Op == FpOpcode::CMP) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] < 0.0 ? y[l] : z[l]; });
    } else if constexpr (Op == FpOpcode::MIN) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] > y[l] ? y[l] : x[l]; });
    } else if constexpr (Op == FpOpcode::MAX) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] > y[l] ? x[l] : y[l]; });
    } else if constexpr (Op == FpOpcode::SLT) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] < y[l] ? 1.0 : 0.0; });
    } else if constexpr (Op == FpOpcode::SGE) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] >= y[l] ? 1.0 : 0.0; });
    } else if constexpr (Op == FpOpcode::FLR) {
        lanesTo<A, Sat>(d, n, [&](int l) { return floorF64(x[l]); });
    } else if constexpr (Op == FpOpcode::FRC) {
        lanesTo<A, Sat>(d, n, [&](int l) { return frcBelowOne<A>(x[l]); });
    }
}

// The scalar result of a scalar or dot-product opcode into one component, rounded once.
template <FpArith A, FpOpcode Op, bool Sat>
void scalarKernel(const MicroOp& m, const Banks& b, int n) {
    double* d = wr(b, m.dst);
    const double* x = rd(b, m.src[0]);
#if defined(__SSE2__)
    // Binary32: the same operations two lanes at a time (fpRcp = 1/x; fpRsq as rsqLanes;
    // the dot products summed left to right), rounded by lanesTo32.
    if constexpr (A == FpArith::Binary32 && Op == FpOpcode::RCP) {
        const __m128d one = _mm_set1_pd(1.0);
        lanesTo32<Sat>(d, n, [&](int l) { return _mm_div_pd(one, _mm_loadu_pd(x + l)); });
        return;
    } else if constexpr (A == FpArith::Binary32 && Op == FpOpcode::RSQ) {
        const __m128d one = _mm_set1_pd(1.0);
        const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll));
        lanesTo32<Sat>(d, n, [&](int l) {
            const __m128d v = _mm_loadu_pd(x + l);
            const __m128d r = _mm_div_pd(one, _mm_sqrt_pd(_mm_and_pd(v, magnitude)));
            const __m128d nan = _mm_cmpunord_pd(v, v);  // NaN stays as is
            return _mm_or_pd(_mm_and_pd(nan, v), _mm_andnot_pd(nan, r));
        });
        return;
    } else if constexpr (A == FpArith::Binary32 && Op == FpOpcode::LG2) {
        double t[kLanes];
        log2F64Lanes(x, t, n);
        lanesTo32<Sat>(d, n, [&](int l) { return _mm_loadu_pd(t + l); });
        return;
    } else if constexpr (A == FpArith::Binary32 &&
                         (Op == FpOpcode::DP3 || Op == FpOpcode::DP4 || Op == FpOpcode::DPH)) {
        const double *a0 = x, *a1 = rd(b, m.src[1]), *a2 = rd(b, m.src[2]);
        const double *b0 = rd(b, m.src[4]), *b1 = rd(b, m.src[5]), *b2 = rd(b, m.src[6]);
        const double *a3 = rd(b, m.src[3]), *b3 = rd(b, m.src[7]);
        lanesTo32<Sat>(d, n, [&](int l) {
            // dotOp, separate: every product and partial sum rounded, the last by lanesTo32
            auto ld = [l](const double* p) { return _mm_loadu_pd(p + l); };
            auto prod = [&](const double* p, const double* q) {
                return roundF32FlushPd(_mm_mul_pd(ld(p), ld(q)));
            };
            __m128d acc = roundF32FlushPd(_mm_add_pd(prod(a0, b0), prod(a1, b1)));
            if constexpr (Op == FpOpcode::DP3) return _mm_add_pd(acc, prod(a2, b2));
            acc = roundF32FlushPd(_mm_add_pd(acc, prod(a2, b2)));
            if constexpr (Op == FpOpcode::DP4) return _mm_add_pd(acc, prod(a3, b3));
            return _mm_add_pd(acc, ld(b3));
        });
        return;
    }
#endif
    if constexpr (Op == FpOpcode::RCP) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpRcp(x[l]); });
    } else if constexpr (Op == FpOpcode::RSQ) {
        double t[kLanes];
        rsqLanes(n, x, t);
        lanesTo<A, Sat>(d, n, [&](int l) { return t[l]; });
    } else if constexpr (Op == FpOpcode::LG2) {
        // fpLg2 is log2F64 (NaN returned as is by both).
        double t[kLanes];
        log2F64Lanes(x, t, n);
        lanesTo<A, Sat>(d, n, [&](int l) { return t[l]; });
    } else if constexpr (Op == FpOpcode::EX2) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpEx2(x[l]); });
    } else if constexpr (Op == FpOpcode::POW) {
        const double* y = rd(b, m.src[1]);
        lanesTo<A, Sat>(d, n, [&](int l) { return fpPow(x[l], y[l]); });
    } else if constexpr (Op == FpOpcode::SIN) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpSin(x[l]); });
    } else if constexpr (Op == FpOpcode::COS) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpCos(x[l]); });
    } else {
        const double *a0 = x, *a1 = rd(b, m.src[1]), *a2 = rd(b, m.src[2]);
        const double *b0 = rd(b, m.src[4]), *b1 = rd(b, m.src[5]), *b2 = rd(b, m.src[6]);
        if constexpr (Op == FpOpcode::DP3) {
            lanesTo<A, Sat>(d, n, [&](int l) {
                return dotOp<A>(FpMad::Separate, Op, a0[l], a1[l], a2[l], 0.0, b0[l], b1[l], b2[l],
                                0.0);
            });
        } else if constexpr (Op == FpOpcode::DP4) {
            const double *a3 = rd(b, m.src[3]), *b3 = rd(b, m.src[7]);
            lanesTo<A, Sat>(d, n, [&](int l) {
                return dotOp<A>(FpMad::Separate, Op, a0[l], a1[l], a2[l], a3[l], b0[l], b1[l],
                                b2[l], b3[l]);
            });
        } else if constexpr (Op == FpOpcode::DPH) {
            const double* bw = rd(b, m.src[7]);
            lanesTo<A, Sat>(d, n, [&](int l) {
                return dotOp<A>(FpMad::Separate, Op, a0[l], a1[l], a2[l], 0.0, b0[l], b1[l], b2[l],
                                bw[l]);
            });
        }
    }
}

// Copies lanes already in the register format (replicated scalar results, deferred writes).
void copyKernel(const MicroOp& m, const Banks& b, int n) {
    std::memmove(wr(b, m.dst), rd(b, m.src[0]), sizeof(double) * size_t(n));  // MOV t.x, t.x
}

// A negated register operand (as `view` forms it).
void negKernel(const MicroOp& m, const Banks& b, int n) {
    double* d = wr(b, m.dst);
    const double* x = rd(b, m.src[0]);
    for (int l = 0; l < n; ++l) d[l] = -x[l];
}

// The registered form of a kernel: micro-op m and the group − 1 that follow it (same kernel),
// one after the other exactly as separate calls would run them — one indirect call per run
// of equal kernels (the components of an instruction, consecutive RCPs, ...).
template <void (*One)(const MicroOp&, const Banks&, int)>
void grouped(const MicroOp& m, const Banks& b, int n) {
    const MicroOp* p = &m;
    for (int j = 0; j < m.group; ++j) One(p[j], b, n);
}

template <FpArith A, bool Sat>
MicroOp::Fn kernelFor(FpOpcode op) {
    switch (op) {
#define TETRAST_FP_COMP(OP) \
    case FpOpcode::OP:      \
        return &grouped<&compKernel<A, FpOpcode::OP, Sat>>;
        TETRAST_FP_COMP(MOV)
        TETRAST_FP_COMP(SWZ)
        TETRAST_FP_COMP(ABS)
        TETRAST_FP_COMP(ADD)
        TETRAST_FP_COMP(SUB)
        TETRAST_FP_COMP(MUL)
        TETRAST_FP_COMP(MAD)
        TETRAST_FP_COMP(LRP)
        TETRAST_FP_COMP(CMP)
        TETRAST_FP_COMP(MIN)
        TETRAST_FP_COMP(MAX)
        TETRAST_FP_COMP(SLT)
        TETRAST_FP_COMP(SGE)
        TETRAST_FP_COMP(FLR)
        TETRAST_FP_COMP(FRC)
#undef TETRAST_FP_COMP
#define TETRAST_FP_SCALAR(OP) \
    case FpOpcode::OP:        \
        return &grouped<&scalarKernel<A, FpOpcode::OP, Sat>>;
        TETRAST_FP_SCALAR(RCP)
        TETRAST_FP_SCALAR(RSQ)
        TETRAST_FP_SCALAR(EX2)
        TETRAST_FP_SCALAR(LG2)
        TETRAST_FP_SCALAR(POW)
        TETRAST_FP_SCALAR(SIN)
        TETRAST_FP_SCALAR(COS)
        TETRAST_FP_SCALAR(DP3)
        TETRAST_FP_SCALAR(DP4)
        TETRAST_FP_SCALAR(DPH)
#undef TETRAST_FP_SCALAR
        default:
            return nullptr;
    }
}

}  // namespace

const MicroOp::Fn kCopyOp = &grouped<&copyKernel>;
const MicroOp::Fn kNegOp = &grouped<&negKernel>;

MicroOp::Fn kernelFor(FpArith a, FpOpcode op, bool sat) {
    // Every lane array a micro-op reads holds values of the register format (attributes,
    // parameters and texels are rounded when loaded, results when written, and the format
    // is closed under negation), on which roundTo is the identity: MOV and SWZ without _SAT
    // are copies.
    if ((op == FpOpcode::MOV || op == FpOpcode::SWZ) && !sat) return kCopyOp;
    switch (a) {
        case FpArith::Binary32:
            return sat ? kernelFor<FpArith::Binary32, true>(op)
                       : kernelFor<FpArith::Binary32, false>(op);
        case FpArith::Fp24:
            return sat ? kernelFor<FpArith::Fp24, true>(op) : kernelFor<FpArith::Fp24, false>(op);
        case FpArith::Binary16:
            return sat ? kernelFor<FpArith::Binary16, true>(op)
                       : kernelFor<FpArith::Binary16, false>(op);
        case FpArith::Binary64:
            return sat ? kernelFor<FpArith::Binary64, true>(op)
                       : kernelFor<FpArith::Binary64, false>(op);
    }
    return nullptr;
}

}  // namespace tetrast::pipeline::fprog
