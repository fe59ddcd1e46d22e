// Numeric formats — see formats.h. All encoders are exact roundings of the exact value:
// binary32 inputs times small integers are exact in binary64; binary64 inputs go through
// integer arithmetic (roundAffine). No libm.
#include "raster/formats.h"

#include <bit>
#include <cstring>

namespace tetrast::raster {

const char* toString(SignedDecode d) { return d == SignedDecode::Nvidia ? "nvidia" : "gl"; }
const char* toString(Comb9Round r) { return r == Comb9Round::Nearest ? "nearest" : "truncate"; }
const char* toString(HalfRound r) { return r == HalfRound::NearestEven ? "even" : "toward_zero"; }
const char* toString(Denormals d) { return d == Denormals::Keep ? "keep" : "flush"; }

namespace {

// floor for |x| < 2^62 (not NaN).
inline int64_t floorToInt(double x) noexcept {
    auto t = static_cast<int64_t>(x);  // toward zero
    if (static_cast<double>(t) > x) --t;
    return t;
}

// round((c·mul + add)/div) exactly; |c| ≤ 2^20, 0 < mul ≤ 2^41, |add| ≤ 2^10, 0 < div ≤ 2^10.
int64_t roundAffine(double c, int64_t mul, int64_t add, int64_t div, FixRound r) noexcept {
    if (c == 0.0) return roundRational(add, div, r);
    const auto bits = std::bit_cast<uint64_t>(c);
    const bool neg = (bits >> 63) != 0;
    const int ex = static_cast<int>((bits >> 52) & 0x7FF);
    const uint64_t frac = bits & ((uint64_t{1} << 52) - 1);
    uint64_t m = ex == 0 ? frac : (frac | (uint64_t{1} << 52));
    int e = ex == 0 ? -1074 : ex - 1075;
    const int tz = std::countr_zero(m);
    m >>= tz;
    e += tz;
    Int128 num, den;
    const Int128 sm = neg ? -static_cast<Int128>(m) : static_cast<Int128>(m);
    if (e >= 0) {
        num = (sm << e) * mul + add;
        den = div;
    } else {
        int E = -e;
        Int128 smm = sm;
        if (E > 100) {
            // |c| < 2^−47: its only effect is which side of add/div the value lies on (the
            // nearest other rounding boundary is ≥ 1/(2·div) away), so ±2^−100 is equivalent.
            smm = neg ? -1 : 1;
            E = 100;
        }
        num = smm * mul + (static_cast<Int128>(add) << E);
        den = static_cast<Int128>(div) << E;
    }
    return roundRational(num, den, r);
}

// The truncating rules (Floor, TowardZero) of the fixed-point colour/texel encoders first
// move 1/kTruncSlack LSB away from zero, so that a decoded grid value — k/(2^n−1) or
// (2k+1)/(2^n−1) rounded to binary32/binary64, which may lie a hair below the exact
// rational — truncates back to k, as the hardware's exact fixed-point value would.
constexpr int64_t kTruncSlack = 256;

int64_t roundAffineColor(double c, int64_t mul, int64_t add, int64_t div, FixRound r) noexcept {
    if (r == FixRound::NearestHalfUp || r == FixRound::NearestEven)
        return roundAffine(c, mul, add, div, r);
    const int64_t T = kTruncSlack;
    const int64_t fl = roundAffine(c, T * mul, T * add + div, T * div, FixRound::Floor);
    if (r == FixRound::Floor || fl >= 0) return fl;                              // ⌊x + 1/T⌋
    return -roundAffine(-c, T * mul, -T * add + div, T * div, FixRound::Floor);  // ⌈x − 1/T⌉
}

inline int64_t roundFloatColor(double x, FixRound r) noexcept {  // x ≥ 0, exact product
    if (r == FixRound::Floor || r == FixRound::TowardZero)
        return roundToInt(x + 1.0 / static_cast<double>(kTruncSlack), FixRound::Floor);
    return roundToInt(x, r);
}

}  // namespace

int64_t roundScaled(double c, int64_t mul, int64_t add, int64_t div, FixRound r) noexcept {
    if (c != c) return 0;
    return roundAffine(c, mul, add, div, r);
}

int64_t roundToInt(double x, FixRound r) noexcept {
    if (x != x) return 0;
    const int64_t fl = floorToInt(x);
    const double frac = x - static_cast<double>(fl);  // exact for |x| < 2^52; 0 above
    switch (r) {
        case FixRound::NearestHalfUp:
            return frac >= 0.5 ? fl + 1 : fl;
        case FixRound::NearestEven:
            if (frac > 0.5) return fl + 1;
            if (frac < 0.5) return fl;
            return (fl & 1) ? fl + 1 : fl;
        case FixRound::Floor:
            return fl;
        case FixRound::TowardZero:
            return (x < 0 && frac != 0.0) ? fl + 1 : fl;
    }
    return fl;
}

int64_t roundRational(Int128 num, Int128 den, FixRound r) noexcept {
    Int128 q = num / den;  // toward zero
    Int128 rem = num - q * den;
    if (rem < 0) {  // make it floor
        q -= 1;
        rem += den;
    }
    switch (r) {
        case FixRound::NearestHalfUp:
            if (2 * rem >= den) q += 1;
            break;
        case FixRound::NearestEven:
            if (2 * rem > den || (2 * rem == den && (q & 1) != 0)) q += 1;
            break;
        case FixRound::Floor:
            break;
        case FixRound::TowardZero:
            if (num < 0 && rem != 0) q += 1;
            break;
    }
    return static_cast<int64_t>(q);
}

// ---- unorm -----------------------------------------------------------------------------------

uint32_t encodeUnorm(double c, int bits, FixRound r) noexcept {
    const uint64_t maxCode = (uint64_t{1} << bits) - 1;
    if (!(c > 0.0)) return 0;  // negatives, −0 and NaN
    if (c >= 1.0) return static_cast<uint32_t>(maxCode);
    const int64_t k = roundAffineColor(c, static_cast<int64_t>(maxCode), 0, 1, r);
    return static_cast<uint32_t>(
        k < 0 ? 0 : (static_cast<uint64_t>(k) > maxCode ? maxCode : static_cast<uint64_t>(k)));
}

uint8_t encodeUnorm8(float c, FixRound r) noexcept {
    if (!(c > 0.f)) return 0;
    if (c >= 1.f) return 255;
    // c·255 is exact in binary64 (24 + 8 significant bits).
    return static_cast<uint8_t>(roundFloatColor(static_cast<double>(c) * 255.0, r));
}

uint16_t encodeUnorm16(float c, FixRound r) noexcept {
    if (!(c > 0.f)) return 0;
    if (c >= 1.f) return 65535;
    return static_cast<uint16_t>(roundFloatColor(static_cast<double>(c) * 65535.0, r));
}

float decodeUnorm8(uint8_t k) noexcept { return static_cast<float>(k) / 255.f; }
float decodeUnorm16(uint16_t k) noexcept { return static_cast<float>(k) / 65535.f; }
double decodeUnorm8d(uint8_t k) noexcept { return static_cast<double>(k) / 255.0; }
double decodeUnorm16d(uint16_t k) noexcept { return static_cast<double>(k) / 65535.0; }
double decodeUnormd(uint32_t k, int bits) noexcept {
    return static_cast<double>(k) / static_cast<double>((uint64_t{1} << bits) - 1);
}

// ---- snorm -----------------------------------------------------------------------------------

double decodeSnormd(int32_t c, int bits, SignedDecode d) noexcept {
    if (d == SignedDecode::Nvidia)
        return static_cast<double>(c) / static_cast<double>(int64_t{1} << (bits - 1));
    return (2.0 * static_cast<double>(c) + 1.0) / static_cast<double>((int64_t{1} << bits) - 1);
}
float decodeSnorm8(int8_t c, SignedDecode d) noexcept {
    if (d == SignedDecode::Nvidia) return static_cast<float>(c) / 128.f;
    return static_cast<float>(2 * static_cast<int>(c) + 1) / 255.f;
}
float decodeSnorm16(int16_t c, SignedDecode d) noexcept {
    if (d == SignedDecode::Nvidia) return static_cast<float>(c) / 32768.f;
    return static_cast<float>(2 * static_cast<int>(c) + 1) / 65535.f;
}

int32_t encodeSnorm(double c, int bits, SignedDecode d, FixRound r) noexcept {
    if (c != c) return 0;
    if (c > 1.0) c = 1.0;
    if (c < -1.0) c = -1.0;
    const int64_t lo = -(int64_t{1} << (bits - 1)), hi = (int64_t{1} << (bits - 1)) - 1;
    int64_t k = d == SignedDecode::Nvidia ? roundAffineColor(c, int64_t{1} << (bits - 1), 0, 1, r)
                                          : roundAffineColor(c, (int64_t{1} << bits) - 1, -1, 2, r);
    if (k < lo) k = lo;
    if (k > hi) k = hi;
    return static_cast<int32_t>(k);
}
int8_t encodeSnorm8(float c, SignedDecode d, FixRound r) noexcept {
    return static_cast<int8_t>(encodeSnorm(static_cast<double>(c), 8, d, r));
}
int16_t encodeSnorm16(float c, SignedDecode d, FixRound r) noexcept {
    return static_cast<int16_t>(encodeSnorm(static_cast<double>(c), 16, d, r));
}

// ---- 9-bit combiner value --------------------------------------------------------------------

int16_t encodeComb9(double x, Comb9Round r) noexcept {
    if (x != x) return 0;
    if (x >= 2.0) return kComb9Max;
    if (x <= -2.0) return kComb9Min;
    // Nearest: exact rounding of x·255. Truncate: floor of the binary64 product, so that every
    // decoded grid value fl(k/255) truncates back to k (the exact product may lie a hair below).
    int64_t k = r == Comb9Round::Nearest ? roundAffine(x, 255, 0, 1, FixRound::NearestHalfUp)
                                         : roundToInt(x * 255.0, FixRound::Floor);
    if (k < kComb9Min) k = kComb9Min;
    if (k > kComb9Max) k = kComb9Max;
    return static_cast<int16_t>(k);
}
double decodeComb9(int16_t k) noexcept { return static_cast<double>(k) / 255.0; }
float decodeComb9f(int16_t k) noexcept { return static_cast<float>(k) / 255.f; }

// ---- minifloats (binary16, fp24) -------------------------------------------------------------

namespace {

struct MiniFormat {
    int expBits, mantBits, bias;
};
constexpr MiniFormat kHalf{5, 10, 15};
constexpr MiniFormat kFp24{7, 16, 63};

// Exact rounding of a binary64 value into a minifloat with IEEE layout (Inf/NaN at the top
// exponent). Flush: results below the minimum normal become ±0.
uint32_t encodeMini(double x, const MiniFormat& f, HalfRound r, Denormals dn) noexcept {
    const auto bits = std::bit_cast<uint64_t>(x);
    const uint32_t sign = static_cast<uint32_t>(bits >> 63) << (f.expBits + f.mantBits);
    const int ex = static_cast<int>((bits >> 52) & 0x7FF);
    const uint64_t frac = bits & ((uint64_t{1} << 52) - 1);
    const uint32_t maxField = (1u << f.expBits) - 1;
    const uint32_t infBits = sign | (maxField << f.mantBits);
    if (ex == 0x7FF) {
        if (frac == 0) return infBits;
        const auto payload = static_cast<uint32_t>(frac >> (52 - f.mantBits));
        return infBits | payload | (1u << (f.mantBits - 1));
    }
    if (ex == 0 && frac == 0) return sign;
    uint64_t m = ex == 0 ? frac : (frac | (uint64_t{1} << 52));
    int e = ex == 0 ? -1074 : ex - 1075;         // |x| = m·2^e
    const int p = 63 - std::countl_zero(m) + e;  // |x| ∈ [2^p, 2^(p+1))
    const int kMin = 1 - f.bias - f.mantBits;    // quantum of denormals / min normal binade
    int k = p - f.mantBits;
    if (k < kMin) k = kMin;
    const int shift = k - e;
    uint64_t q;
    if (shift <= 0) {
        q = m << (-shift);  // exact (x is coarser than the target grid); q < 2^(mant+1)
    } else if (shift > 60) {
        // |x| < quantum/2^7: rounds to 0 (RNE and RTZ alike).
        q = 0;
    } else {
        q = m >> shift;
        const uint64_t rem = m & ((uint64_t{1} << shift) - 1);
        const uint64_t half = uint64_t{1} << (shift - 1);
        if (r == HalfRound::NearestEven && (rem > half || (rem == half && (q & 1) != 0))) ++q;
    }
    const uint64_t hidden = uint64_t{1} << f.mantBits;
    if (q >= 2 * hidden) {  // rounding carried into the next binade
        q >>= 1;
        ++k;
    }
    if (q < hidden) {  // denormal (or zero) result
        if (dn == Denormals::Flush) return sign;
        return sign | static_cast<uint32_t>(q);
    }
    const int field = k + f.mantBits + f.bias;
    if (field >= static_cast<int>(maxField)) {
        if (r == HalfRound::NearestEven) return infBits;
        return sign | ((maxField - 1) << f.mantBits) | static_cast<uint32_t>(hidden - 1);
    }
    return sign | (static_cast<uint32_t>(field) << f.mantBits) | static_cast<uint32_t>(q - hidden);
}

}  // namespace

uint16_t encodeHalf(double x, HalfRound r, Denormals dn) noexcept {
    return static_cast<uint16_t>(encodeMini(x, kHalf, r, dn));
}
uint16_t encodeHalf(float x, HalfRound r, Denormals dn) noexcept {
    // Bit-level binary32 → binary16 (the hot path of fp16 blending and texture upload); the
    // same results as encodeMini on the widened value (tested over dense bit patterns).
    const auto bits = std::bit_cast<uint32_t>(x);
    const auto sign = static_cast<uint16_t>((bits >> 16) & 0x8000u);
    const uint32_t a = bits & 0x7FFFFFFFu;
    const bool rne = r == HalfRound::NearestEven;
    if (a >= 0x7F800000u) {  // Inf / NaN
        if (a == 0x7F800000u) return static_cast<uint16_t>(sign | 0x7C00u);
        return static_cast<uint16_t>(sign | 0x7E00u | ((a >> 13) & 0x3FFu));
    }
    if (rne ? a >= 0x477FF000u : a >= 0x477FE000u)  // RNE: ≥ 65520 → Inf; RTZ: ≥ 65504 → max
        return static_cast<uint16_t>(sign | (rne ? 0x7C00u : 0x7BFFu));
    const uint32_t e = a >> 23;
    uint32_t q, rem, halfway;
    if (e >= 113) {  // normal binary16 range (≥ 2^−14)
        q = ((e - 112) << 10) | ((a & 0x7FFFFFu) >> 13);
        rem = a & 0x1FFFu;
        halfway = 0x1000u;
    } else {
        if (e < 102) return sign;  // |x| < 2^−25: below half the smallest denormal
        // Denormal result: units of 2^−24, significand m·2^(e−150) → shift = 126 − e.
        const uint32_t m = (a & 0x7FFFFFu) | 0x800000u;
        const uint32_t shift = 126 - e;  // 14..24
        q = m >> shift;
        rem = m & ((1u << shift) - 1);
        halfway = 1u << (shift - 1);
    }
    if (rne && (rem > halfway || (rem == halfway && (q & 1u)))) ++q;  // carries are exact
    if (dn == Denormals::Flush && q < 0x400u) return sign;
    return static_cast<uint16_t>(sign | q);
}

float decodeHalf(uint16_t h, Denormals dn) noexcept {
    const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
    const uint32_t e = (h >> 10) & 0x1F;
    const uint32_t m = h & 0x3FF;
    uint32_t out;
    if (e == 0) {
        if (m == 0 || dn == Denormals::Flush) return std::bit_cast<float>(sign);
        const float v = static_cast<float>(m) * 0x1p-24f;  // exact
        return sign ? -v : v;
    }
    if (e == 31) {
        out = sign | 0x7F800000u | (m << 13);
    } else {
        out = sign | ((e - 15 + 127) << 23) | (m << 13);
    }
    return std::bit_cast<float>(out);
}

uint32_t encodeFp24(double x, HalfRound r) noexcept {
    return encodeMini(x, kFp24, r, Denormals::Flush);
}
uint32_t encodeFp24(float x, HalfRound r) noexcept {
    return encodeMini(static_cast<double>(x), kFp24, r, Denormals::Flush);
}
float decodeFp24(uint32_t bits) noexcept {
    const uint32_t sign = (bits & 0x800000u) << 8;
    const uint32_t e = (bits >> 16) & 0x7F;
    const uint32_t m = bits & 0xFFFF;
    if (e == 0) return std::bit_cast<float>(sign);
    if (e == 127) return std::bit_cast<float>(sign | 0x7F800000u | (m << 7));
    return std::bit_cast<float>(sign | ((e - kFp24Bias + 127) << 23) | (m << 7));
}

// ---- fx12 ------------------------------------------------------------------------------------

int16_t encodeFx12(double x, FixRound r) noexcept {
    if (x != x) return 0;
    if (x >= 4.0) return kFx12Max;
    if (x <= -4.0) return kFx12Min;
    int64_t k = roundToInt(x * 1024.0, r);  // power-of-two scaling: exact
    if (k < kFx12Min) k = kFx12Min;
    if (k > kFx12Max) k = kFx12Max;
    return static_cast<int16_t>(k);
}
int16_t encodeFx12(float x, FixRound r) noexcept { return encodeFx12(static_cast<double>(x), r); }

// ---- depth -----------------------------------------------------------------------------------

uint32_t encodeDepth24(double z) noexcept {
    if (!(z > 0.0)) return 0;
    if (z >= 1.0) return kDepth24Max;
    return static_cast<uint32_t>(roundAffine(z, kDepth24Max, 0, 1, FixRound::NearestHalfUp));
}
uint32_t encodeDepth24(float z) noexcept {
    if (!(z > 0.f)) return 0;
    if (z >= 1.f) return kDepth24Max;
    // z·(2^24−1) is exact in binary64 (24 + 24 bits).
    return static_cast<uint32_t>(
        roundToInt(static_cast<double>(z) * double{kDepth24Max}, FixRound::NearestHalfUp));
}
double decodeDepth24(uint32_t k) noexcept {
    return static_cast<double>(k) / static_cast<double>(kDepth24Max);
}

}  // namespace tetrast::raster
