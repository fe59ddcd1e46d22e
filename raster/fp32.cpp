// Software binary32 rounding (see fp32.h for the method and its contract).
#include "raster/fp32.h"

#include <array>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tetrast::raster {
namespace {

__extension__ typedef unsigned __int128 U128;  // exact 72-bit products

constexpr float kFltMax = std::numeric_limits<float>::max();

bool signBit(float x) { return (f32Bits(x) >> 31) != 0; }

// 1/k for the series below (compile-time, correctly rounded binary64).
constexpr auto kInverse = [] {
    std::array<double, 32> t{};
    for (std::size_t k = 1; k < t.size(); ++k) t[k] = 1.0 / static_cast<double>(k);
    return t;
}();

// x = mant · 2^exp with mant in [2^23, 2^24) for finite non-zero x (denormals normalised).
void decompose(float x, uint64_t& mant, int& exp) {
    const uint32_t b = f32Bits(x) & 0x7FFFFFFFu;
    const int e = static_cast<int>(b >> 23);
    uint64_t m = b & 0x7FFFFFu;
    if (e == 0) {
        int shift = 0;
        while (m < (uint64_t{1} << 23)) {
            m <<= 1;
            ++shift;
        }
        mant = m;
        exp = -149 - shift;
    } else {
        mant = m | (uint64_t{1} << 23);
        exp = e - 150;
    }
}

// Compares M · 2^e with 2^k for M > 0: returns -1, 0, +1.
int comparePow2(U128 m, int e, int k) {
    // M · 2^e  vs  2^k  ⇔  M vs 2^(k−e)
    const int s = k - e;
    if (s < 0) return 1;  // M >= 1 > 2^s
    if (s >= 127) return -1;
    const U128 rhs = static_cast<U128>(1) << s;
    return m < rhs ? -1 : (m > rhs ? 1 : 0);
}

// Sign of  Y^2 · X · 2^(2·ey + ex) − 1, i.e. compares (Y · 2^ey)^2 · x with 1 — tells on which
// side of 1/sqrt(x) the candidate Y · 2^ey lies.
int compareRsq(uint64_t y, int ey, uint64_t x, int ex) {
    const U128 lhs = static_cast<U128>(y) * y * x;
    return comparePow2(lhs, 2 * ey + ex, 0);
}

// Finds the binary32 value floor-or-nearest of 1/sqrt(x) for finite x > 0.
float rsqrtCore(float x, bool nearest) {
    uint64_t mx;
    int ex;
    decompose(x, mx, ex);
    // Candidate from binary64 (within a few ulp of binary32), then fixed up exactly.
    const double approx = 1.0 / __builtin_sqrt(static_cast<double>(x));
    float f = static_cast<float>(approx);
    uint64_t y;
    int ey;
    decompose(f, y, ey);
    auto dec = [&] {
        if (--y < (uint64_t{1} << 23)) {
            y = (uint64_t{1} << 24) - 1;
            --ey;
        }
    };
    auto inc = [&] {
        if (++y == (uint64_t{1} << 24)) {
            y = uint64_t{1} << 23;
            ++ey;
        }
    };
    while (compareRsq(y, ey, mx, ex) > 0) dec();  // candidate above the exact value
    for (;;) {                                    // largest Y with Y·2^ey <= exact
        uint64_t y1 = y + 1;
        int ey1 = ey;
        if (y1 == (uint64_t{1} << 24)) {
            y1 = uint64_t{1} << 23;
            ++ey1;
        }
        if (compareRsq(y1, ey1, mx, ex) > 0) break;
        inc();
    }
    if (nearest) {
        // Midpoint (2Y + 1) · 2^(ey − 1): exact value above it → round up.  (A tie would need
        // x = 1/m^2 for an odd 25-bit m, which is not a binary32 value, but it is handled.)
        const int c = compareRsq(2 * y + 1, ey - 1, mx, ex);
        if (c < 0 || (c == 0 && (y & 1) != 0)) inc();
    }
    const int biased = ey + 150;
    // 1/sqrt of a binary32 lies in (2^-64, 2^75): always a normal binary32.
    const uint32_t bits =
        (static_cast<uint32_t>(biased) << 23) | (static_cast<uint32_t>(y) & 0x7FFFFFu);
    return f32FromBits(bits);
}

}  // namespace

float roundToF32RtzSpecial(double hi) {
    if (isNaN64(hi) || isInf64(hi)) return static_cast<float>(hi);
    return hi > 0 ? kFltMax : -kFltMax;  // finite overflow truncates to the largest value
}

float addRtz(float a, float b) {
    if (isNaN32(a) || isNaN32(b) || isInf32(a) || isInf32(b)) return a + b;
    const double da = a, db = b;
    const double s = da + db;
    // TwoSum (Knuth): s + err == da + db exactly.
    const double bv = s - da;
    const double av = s - bv;
    const double err = (da - av) + (db - bv);
    return roundToF32Rtz(s, err);
}

float mulRtz(float a, float b) {
    if (isNaN32(a) || isNaN32(b) || isInf32(a) || isInf32(b)) return a * b;
    // 24 × 24 significant bits: the binary64 product is exact.
    return roundToF32Rtz(static_cast<double>(a) * static_cast<double>(b));
}

float divRtz(float a, float b) {
    if (isNaN32(a) || isNaN32(b) || isInf32(a) || isInf32(b) || a == 0.0f || b == 0.0f)
        return a / b;
    const double q = static_cast<double>(a) / static_cast<double>(b);
    const float f = static_cast<float>(q);
    if (isInf32(f)) return q > 0 ? kFltMax : -kFltMax;
    if (f == 0.0f) return f;
    // rem = a − f·b is exact (f·b exact in binary64 and within a factor two of a), and
    // exact − f = rem / b, whose sign binary64 division preserves.
    const double rem = static_cast<double>(a) - static_cast<double>(f) * static_cast<double>(b);
    return roundToF32Rtz(static_cast<double>(f), rem / static_cast<double>(b));
}

float rsqrtRtz(float x) {
    if (isNaN32(x)) return x + x;
    if (x == 0.0f)
        return signBit(x) ? -std::numeric_limits<float>::infinity()
                          : std::numeric_limits<float>::infinity();
    if (x < 0.0f) return std::numeric_limits<float>::quiet_NaN();
    if (isInf32(x)) return 0.0f;
    return rsqrtCore(x, false);
}

float rsqrtRne(float x) {
    if (isNaN32(x)) return x + x;
    if (x == 0.0f)
        return signBit(x) ? -std::numeric_limits<float>::infinity()
                          : std::numeric_limits<float>::infinity();
    if (x < 0.0f) return std::numeric_limits<float>::quiet_NaN();
    if (isInf32(x)) return 0.0f;
    return rsqrtCore(x, true);
}

double rsqrtF64(double x) {
    // Two correctly rounded IEEE operations (sqrt, divide); within 1 ulp of binary64.
    return 1.0 / __builtin_sqrt(x);
}

float floorF32(float x) {
    if (isNaN32(x) || isInf32(x) || x == 0.0f) return x;
    if (x >= 8388608.0f || x <= -8388608.0f) return x;  // already integral
    float t = static_cast<float>(static_cast<int32_t>(x));
    if (t > x) t -= 1.0f;
    if (t == 0.0f && signBit(x)) t = -0.0f;
    return t;
}

double floorF64(double x) {
    if (isNaN64(x) || isInf64(x) || x == 0.0) return x;
    if (x >= 4503599627370496.0 || x <= -4503599627370496.0) return x;
    double t = static_cast<double>(static_cast<int64_t>(x));
    if (t > x) t -= 1.0;
    if (t == 0.0 && x < 0.0) t = -0.0;
    return t;
}

double scaleF64(double x, int n) {
    auto pow2 = [](int k) {  // k in [-1022, 1023]
        return f64FromBits(static_cast<uint64_t>(k + 1023) << 52);
    };
    while (n > 1023) {
        x *= pow2(1023);
        n -= 1023;
        if (isInf64(x)) return x;
    }
    while (n < -1022) {
        x *= pow2(-1022);
        n += 1022;
        if (x == 0.0) return x;
    }
    return x * pow2(n);
}

double exp2F64(double x) {
    if (isNaN64(x)) return x;
    if (x >= 1024.0) return std::numeric_limits<double>::infinity();
    if (x < -1080.0) return 0.0;
    const double n = floorF64(x);
    const double f = x - n;  // exact, in [0, 1)
    // e^r with r = f·ln2 in [0, 0.694): Taylor series to r^22/22! (< 1e-23), Horner form.
    constexpr double kLn2 = 0.6931471805599453094;
    const double r = f * kLn2;
    double sum = 1.0;
    for (int k = 22; k >= 1; --k) sum = 1.0 + sum * r * kInverse[static_cast<std::size_t>(k)];
    return scaleF64(sum, static_cast<int>(n));
}

double log2F64(double x) {
    if (isNaN64(x)) return x;
    if (x < 0.0) return std::numeric_limits<double>::quiet_NaN();
    if (x == 0.0) return -std::numeric_limits<double>::infinity();
    if (isInf64(x)) return x;
    if ((f64Bits(x) & 0x7FF0000000000000ull) == 0)              // denormal: normalise
        return log2F64Normal(x * 18014398509481984.0, 1077.0);  // 2^54, bias 1023 + 54
    return log2F64Normal(x);
}

#if defined(__SSE2__)
namespace {
// log2F64Normal (bias 1023) operation for operation on K vectors of two lanes each, the K
// dependency chains (a division and a 15-step Horner recurrence each) written interleaved
// so that they overlap in the pipeline: one chain alone is latency bound.  Returns the
// movemask bits of the lanes outside log2F64Normal's domain.
template <size_t K>
inline int log2Vectors(const double* x, double* out) {
    const __m128d one = _mm_set1_pd(1.0), half = _mm_set1_pd(0.5);
    const __m128d two52 = _mm_set1_pd(4503599627370496.0), bias = _mm_set1_pd(1023.0);
    const __m128d sqrt2 = _mm_set1_pd(1.4142135623730951);
    const __m128i two52Bits = _mm_set1_epi64x(0x4330000000000000ll);
    const __m128i mantMask = _mm_set1_epi64x(0x000FFFFFFFFFFFFFll);
    const __m128i oneBits = _mm_set1_epi64x(0x3FF0000000000000ll);
    const __m128d minNormal = _mm_set1_pd(0x1p-1022);
    const __m128d maxFinite = _mm_set1_pd(std::numeric_limits<double>::max());
    int outside = 0;
    __m128d e[K], t[K], s2[K], sum[K];
    for (size_t k = 0; k < K; ++k) {
        const __m128d v = _mm_loadu_pd(x + 2 * k);
        // isPositiveNormal64 as comparisons (NaN fails both).
        outside |= 3 & ~_mm_movemask_pd(
                           _mm_and_pd(_mm_cmpge_pd(v, minNormal), _mm_cmple_pd(v, maxFinite)));
        const __m128i b = _mm_castpd_si128(v);
        e[k] = _mm_castsi128_pd(_mm_or_si128(two52Bits, _mm_srli_epi64(b, 52)));
        e[k] = _mm_sub_pd(_mm_sub_pd(e[k], two52), bias);
        __m128d m = _mm_castsi128_pd(_mm_or_si128(_mm_and_si128(b, mantMask), oneBits));
        const __m128d high = _mm_cmpgt_pd(m, sqrt2);
        m = _mm_mul_pd(m, _mm_or_pd(_mm_and_pd(high, half), _mm_andnot_pd(high, one)));
        e[k] = _mm_add_pd(e[k], _mm_and_pd(high, one));
        t[k] = _mm_div_pd(_mm_sub_pd(m, one), _mm_add_pd(m, one));
        s2[k] = _mm_mul_pd(t[k], t[k]);
        sum[k] = _mm_set1_pd(1.0 / 29.0);
    }
    static constexpr double kCoef[14] = {1.0 / 27.0, 1.0 / 25.0, 1.0 / 23.0, 1.0 / 21.0, 1.0 / 19.0,
                                         1.0 / 17.0, 1.0 / 15.0, 1.0 / 13.0, 1.0 / 11.0, 1.0 / 9.0,
                                         1.0 / 7.0,  1.0 / 5.0,  1.0 / 3.0,  1.0};
    for (size_t j = 0; j < 14; ++j) {
        const __m128d cj = _mm_set1_pd(kCoef[j]);
        for (size_t k = 0; k < K; ++k) sum[k] = _mm_add_pd(cj, _mm_mul_pd(s2[k], sum[k]));
    }
    for (size_t k = 0; k < K; ++k) {
        const __m128d lnm = _mm_mul_pd(_mm_mul_pd(_mm_set1_pd(2.0), t[k]), sum[k]);
        _mm_storeu_pd(out + 2 * k,
                      _mm_add_pd(e[k], _mm_mul_pd(lnm, _mm_set1_pd(1.4426950408889634074))));
    }
    return outside;
}
}  // namespace
#endif

void log2F64Lanes(const double* x, double* out, int n) {
    int i = 0;
    int outside = 0;  // some lane is outside log2F64Normal's domain
#if defined(__SSE2__)
    for (; i + 8 <= n; i += 8) outside |= log2Vectors<4>(x + i, out + i);
    for (; i + 2 <= n; i += 2) outside |= log2Vectors<1>(x + i, out + i);
#endif
    for (; i < n; ++i) {
        out[i] = log2F64Normal(x[i]);
        outside |= isPositiveNormal64(x[i]) ? 0 : 1;
    }
    if (outside == 0) return;
    // The lanes outside log2F64Normal's domain (its value there is meaningless).
    for (int k = 0; k < n; ++k)
        if (!isPositiveNormal64(x[k])) out[k] = log2F64(x[k]);
}

}  // namespace tetrast::raster
