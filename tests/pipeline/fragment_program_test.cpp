// ARB fragment programs: every instruction against an independent scalar model at each
// register format (binary32, fp24, binary16, binary64), special values and _SAT; every
// binary16 input for the unary ops; fp24 rounding over whole binades; KIL, result.depth,
// fragment.position and textures through the Device; the Kraus et al. 2004 §4.2 alpha
// dithering program; thread-count independence.
#include "pipeline/fragment_program.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "pipeline/device.h"
#include "pipeline/fp_test_util.h"
#include "test_data.h"

namespace tetrast::pipeline {
namespace {

using namespace fptest;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double sat(double x) { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }

// Inputs: special values, values near format limits, and seeded random values.
std::vector<double> sampleValues(uint32_t seed, size_t randomCount) {
    std::vector<double> v = {0.0,     -0.0,    1.0,   -1.0,     0.5,      -0.5,    2.0,
                             3.0,     -2.5,    kInf,  -kInf,    kNaN,     1e-40,   -1e-40,
                             0x1p-24, 0x1p-70, 1e30,  -1e30,    65504.0,  65520.0, 3.14159265,
                             0.1,     1e-5,    100.0, 0x1p-126, -0x1p-14, 0.999,   1.0000001};
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> mant(-4.0, 4.0);
    std::uniform_int_distribution<int> ex(-20, 20);
    for (size_t i = 0; i < randomCount; ++i) v.push_back(std::ldexp(mant(rng), ex(rng)));
    return v;
}

struct OpCase {
    const char* name;
    int arity;
    bool scalar;  // operands .x, result replicated
    // Model on quantized operand components (a, b, c), component index comp.
    // `f` is the register format (fp.mad = separate rounds products and partial sums into it).
    std::function<double(const Vec4&, const Vec4&, const Vec4&, size_t, FpArith)> model;
    bool exact;  // bit-exact, else within half an ulp of the binary64 reference
};

// The first partial sum of a dot product with every product and sum rounded (fp.mad =
// separate): round(round(a.x·b.x) + round(a.y·b.y)).
double dot3(FpArith f, const Vec4& a, const Vec4& b) {
    return quantize(f, quantize(f, a[0] * b[0]) + quantize(f, a[1] * b[1]));
}

const std::vector<OpCase>& opCases() {
    static const std::vector<OpCase> cases = {
        {"ADD", 2, false, [](auto& a, auto& b, auto&, size_t c, FpArith) { return a[c] + b[c]; },
         true},
        {"SUB", 2, false, [](auto& a, auto& b, auto&, size_t c, FpArith) { return a[c] - b[c]; },
         true},
        {"MUL", 2, false, [](auto& a, auto& b, auto&, size_t c, FpArith) { return a[c] * b[c]; },
         true},
        {"MAD", 3, false,
         [](auto& a, auto& b, auto& d, size_t c, FpArith f) {
             return quantize(f, a[c] * b[c]) + d[c];  // fp.mad = separate
         },
         true},
        {"LRP", 3, false,
         [](auto& a, auto& b, auto& d, size_t c, FpArith) {
             return a[c] * b[c] + (1.0 - a[c]) * d[c];
         },
         true},
        {"CMP", 3, false,
         [](auto& a, auto& b, auto& d, size_t c, FpArith) { return a[c] < 0 ? b[c] : d[c]; }, true},
        {"MIN", 2, false,
         [](auto& a, auto& b, auto&, size_t c, FpArith) { return a[c] > b[c] ? b[c] : a[c]; },
         true},
        {"MAX", 2, false,
         [](auto& a, auto& b, auto&, size_t c, FpArith) { return a[c] > b[c] ? a[c] : b[c]; },
         true},
        {"SLT", 2, false,
         [](auto& a, auto& b, auto&, size_t c, FpArith) { return a[c] < b[c] ? 1.0 : 0.0; }, true},
        {"SGE", 2, false,
         [](auto& a, auto& b, auto&, size_t c, FpArith) { return a[c] >= b[c] ? 1.0 : 0.0; }, true},
        {"ABS", 1, false, [](auto& a, auto&, auto&, size_t c, FpArith) { return std::fabs(a[c]); },
         true},
        {"FLR", 1, false, [](auto& a, auto&, auto&, size_t c, FpArith) { return std::floor(a[c]); },
         true},
        {"FRC", 1, false,
         [](auto& a, auto&, auto&, size_t c, FpArith f) {
             const double v = a[c] - std::floor(a[c]), below = 1.0 - ulp(f, 0.75);
             return v > below ? below : v;  // fp.frc = below_one
         },
         true},
        {"MOV", 1, false, [](auto& a, auto&, auto&, size_t c, FpArith) { return a[c]; }, true},
        {"DP3", 2, false,
         [](auto& a, auto& b, auto&, size_t, FpArith f) {
             return dot3(f, a, b) + quantize(f, a[2] * b[2]);
         },
         true},
        {"DP4", 2, false,
         [](auto& a, auto& b, auto&, size_t, FpArith f) {
             return quantize(f, dot3(f, a, b) + quantize(f, a[2] * b[2])) +
                    quantize(f, a[3] * b[3]);
         },
         true},
        {"DPH", 2, false,
         [](auto& a, auto& b, auto&, size_t, FpArith f) {
             return quantize(f, dot3(f, a, b) + quantize(f, a[2] * b[2])) + b[3];
         },
         true},
        {"DST", 2, false,
         [](auto& a, auto& b, auto&, size_t c, FpArith) {
             return c == 0 ? 1.0 : c == 1 ? a[1] * b[1] : c == 2 ? a[2] : b[3];
         },
         true},
        {"RCP", 1, true, [](auto& a, auto&, auto&, size_t, FpArith) { return 1.0 / a[0]; }, true},
        {"RSQ", 1, true,
         [](auto& a, auto&, auto&, size_t, FpArith) { return 1.0 / std::sqrt(std::fabs(a[0])); },
         false},
        {"EX2", 1, true, [](auto& a, auto&, auto&, size_t, FpArith) { return std::exp2(a[0]); },
         false},
        {"LG2", 1, true,
         [](auto& a, auto&, auto&, size_t, FpArith) {
             return a[0] == 0 ? -kInf : (a[0] < 0 ? kNaN : std::log2(a[0]));
         },
         false},
        {"SIN", 1, true, [](auto& a, auto&, auto&, size_t, FpArith) { return std::sin(a[0]); },
         false},
        {"COS", 1, true, [](auto& a, auto&, auto&, size_t, FpArith) { return std::cos(a[0]); },
         false},
        {"POW", 2, true,
         [](auto& a, auto& b, auto&, size_t, FpArith) {
             // exp2(b·log2 a): a < 0 → NaN, 0^0 → NaN (NV_fragment_program specials).
             const double l = a[0] == 0 ? -kInf : (a[0] < 0 ? kNaN : std::log2(a[0]));
             return std::exp2(b[0] * l);
         },
         false},
    };
    return cases;
}

// True if `got` is what rounding `ref` (binary64 reference) into the format gives, allowing
// the neighbour only where ref lies within half an ulp (+1e-9 relative) of got — i.e. got is
// a correct rounding of a value within 1e-9 ulp of ref.  Binary64: 4 ulp of slack.
// relSlack: extra relative error the definition itself carries (POW = exp2(b·log2 a) loses
// |b·log2 a|·2^-52 in binary64).
bool matchesApprox(FpArith a, double got, double ref, double relSlack = 0.0) {
    const double q = quantize(a, ref);
    if (sameValue(got, q)) return true;
    if (got != got || q != q) return false;
    if (std::isinf(got) || std::isinf(q)) return false;
    const double u = ulp(a, ref);
    const double tol =
        (a == FpArith::Binary64 ? 4.0 * u : 0.5 * u * (1.0 + 1e-9)) + relSlack * std::fabs(ref);
    return std::fabs(got - ref) <= tol;
}

std::string programFor(const OpCase& op, bool saturate) {
    const std::string sw = op.scalar ? ".x" : "";
    std::string s = "!!ARBfp1.0\n";
    s += std::string(op.name) + (saturate ? "_SAT" : "") + " result.color";
    for (int i = 0; i < op.arity; ++i) s += ", fragment.texcoord[" + std::to_string(i) + "]" + sw;
    s += ";\nEND\n";
    return s;
}

TEST(FragmentProgram, EveryAluInstructionMatchesTheScalarModelAtEveryPrecision) {
    const std::vector<double> values = sampleValues(7, 40);
    std::mt19937 rng(11);
    std::uniform_int_distribution<size_t> pick(0, values.size() - 1);
    constexpr size_t kFragments = 1024;
    std::vector<Vec4> in[3];
    for (auto& v : in) {
        v.resize(kFragments);
        for (auto& f : v)
            for (double& c : f) c = values[pick(rng)];
    }
    // The first fragments pair every special value with every other in component x.
    for (size_t i = 0; i < 28 * 28 && i < kFragments; ++i) {
        in[0][i][0] = values[i / 28];
        in[1][i][0] = values[i % 28];
    }
    for (FpArith a : kAllArith) {
        for (const OpCase& op : opCases()) {
            for (bool saturate : {false, true}) {
                SCOPED_TRACE(std::string(op.name) + (saturate ? "_SAT " : " ") + fpArithName(a));
                const FragmentProgramStage stage = makeStage(programFor(op, saturate), a);
                const LaneRun r = runLanes(stage, in[0], in[1], in[2]);
                int bad = 0;
                for (size_t f = 0; f < kFragments && bad < 5; ++f) {
                    Vec4 q[3];
                    for (int i = 0; i < 3; ++i)
                        for (int c = 0; c < 4; ++c)
                            q[i][size_t(c)] = quantize(a, in[i][f][size_t(c)]);
                    for (int c = 0; c < 4; ++c) {
                        const double ref = op.model(q[0], q[1], q[2], size_t(c), a);
                        const double slack =
                            std::string(op.name) == "POW" && a == FpArith::Binary64
                                ? (std::fabs(q[1][0] * std::log2(std::fabs(q[0][0]))) + 2) * 0x1p-51
                                : 0.0;
                        const double got = r.color[f][size_t(c)];
                        double want = quantize(a, ref);
                        bool ok =
                            op.exact ? sameValue(got, want) : matchesApprox(a, got, ref, slack);
                        if (saturate)
                            ok = op.exact ? sameValue(got, sat(want))
                                          : matchesApprox(a, got, sat(ref), slack) ||
                                                sameValue(got, sat(want));
                        if (!ok) {
                            ++bad;
                            ADD_FAILURE()
                                << "fragment " << f << " comp " << c << ": a=" << q[0][size_t(c)]
                                << " b=" << q[1][size_t(c)] << " c=" << q[2][size_t(c)] << " got "
                                << got << " want " << (saturate ? sat(want) : want);
                        }
                    }
                }
            }
        }
    }
}

Vec4 one(const FragmentProgramStage& s, Vec4 a, Vec4 b = {}, Vec4 c = {}) {
    return runLanes(s, {a}, {b}, {c}).color[0];
}

TEST(FragmentProgram, SpecialValuesOfTheNvFragmentProgramTable) {
    for (FpArith a : kAllArith) {
        SCOPED_TRACE(fpArithName(a));
        auto run = [&](const char* op, double x, double y = 0) {
            const bool binary = std::string(op) == "POW";
            const std::string src = std::string("!!ARBfp1.0\n") + op +
                                    " result.color, fragment.texcoord[0].x" +
                                    (binary ? ", fragment.texcoord[1].x" : "") + ";\nEND\n";
            return one(makeStage(src, a), {x, 0, 0, 0}, {y, 0, 0, 0})[0];
        };
        EXPECT_TRUE(sameValue(run("RSQ", -0.0), kInf));  // RSQ takes |x|
        EXPECT_TRUE(sameValue(run("RSQ", 0.0), kInf));
        EXPECT_TRUE(sameValue(run("RSQ", -4.0), 0.5));
        EXPECT_TRUE(sameValue(run("RSQ", kInf), 0.0));
        EXPECT_TRUE(sameValue(run("RCP", -0.0), -kInf));
        EXPECT_TRUE(sameValue(run("RCP", -kInf), -0.0));
        EXPECT_TRUE(sameValue(run("RCP", 1.0), 1.0));
        EXPECT_TRUE(sameValue(run("LG2", 0.0), -kInf));
        EXPECT_TRUE(sameValue(run("LG2", -0.0), -kInf));
        EXPECT_TRUE(std::isnan(run("LG2", -1.0)));
        EXPECT_TRUE(sameValue(run("LG2", 8.0), 3.0));
        EXPECT_TRUE(sameValue(run("EX2", -kInf), 0.0));
        EXPECT_TRUE(sameValue(run("EX2", 3.0), 8.0));
        EXPECT_TRUE(std::isnan(run("POW", 0.0, 0.0)));
        EXPECT_TRUE(sameValue(run("POW", 2.0, 10.0), 1024.0));
        EXPECT_TRUE(std::isnan(run("SIN", kInf)));
        // 0·Inf = NaN in MUL and MAD; −0 == +0 in SLT/SGE.
        const auto mul = makeStage(
            "!!ARBfp1.0\nMUL result.color, fragment.texcoord[0], "
            "fragment.texcoord[1];\nEND\n",
            a);
        EXPECT_TRUE(std::isnan(one(mul, {0, 1, 0, 0}, {kInf, 1, 0, 0})[0]));
        const auto sge = makeStage(
            "!!ARBfp1.0\nSGE result.color, fragment.texcoord[0], "
            "fragment.texcoord[1];\nEND\n",
            a);
        EXPECT_EQ(one(sge, {-0.0, 0, 0, 0}, {0.0, 0, 0, 0})[0], 1.0);
        // _SAT: NaN → 0, −0 → +0.
        const auto satp =
            makeStage("!!ARBfp1.0\nMOV_SAT result.color, fragment.texcoord[0];\nEND\n", a);
        const Vec4 s = one(satp, {kNaN, -0.0, 7.0, 0.25});
        EXPECT_TRUE(sameValue(s[0], 0.0));
        EXPECT_TRUE(sameValue(s[1], 0.0));
        EXPECT_EQ(s[2], 1.0);
        EXPECT_EQ(s[3], 0.25);
    }
}

TEST(FragmentProgram, DenormalsPerFormat) {
    const std::string src =
        "!!ARBfp1.0\nADD result.color, fragment.texcoord[0], fragment.texcoord[1];\nEND\n";
    // binary32 flushes on load and on results; binary16 keeps its denormals; fp24 has none.
    EXPECT_TRUE(sameValue(
        one(makeStage(src, FpArith::Binary32), {1e-40, 0x1p-126, 0, 0}, {0, -0x1p-127, 0, 0})[0],
        0.0));
    EXPECT_TRUE(sameValue(
        one(makeStage(src, FpArith::Binary32), {0, 0x1p-126, 0, 0}, {0, -0x1p-127, 0, 0})[1],
        0x1p-126));  // −2^-127 is a denormal: read as −0
    EXPECT_TRUE(sameValue(
        one(makeStage(src, FpArith::Binary32), {0, 0x1.8p-126, 0, 0}, {0, -0x1p-126, 0, 0})[1],
        0.0));  // the result 2^-127 is a denormal: flushed to +0
    EXPECT_TRUE(
        sameValue(one(makeStage(src, FpArith::Binary16), {0x1p-24, 0, 0, 0}, {0x1p-24, 0, 0, 0})[0],
                  0x1p-23));
    EXPECT_TRUE(sameValue(one(makeStage(src, FpArith::Fp24), {0x1.8p-62, 0x1p-62, 0, 0},
                              {-0x1p-62, -0x1.8p-63, 0, 0})[0],
                          0.0));  // 2^-63 is below fp24's smallest normal 2^-62: +0
    EXPECT_TRUE(sameValue(one(makeStage(src, FpArith::Fp24), {0x1.8p-62, 0x1p-62, 0, 0},
                              {-0x1p-62, -0x1.8p-63, 0, 0})[1],
                          0x1p-62));  // −1.5·2^-63 reads as −0
    EXPECT_TRUE(sameValue(
        one(makeStage(src, FpArith::Binary64), {0x1p-1074, 0, 0, 0}, {0x1p-1074, 0, 0, 0})[0],
        0x1p-1073));
}

// Every binary16 input for the unary instructions: the result is the correct rounding of the
// binary64 reference (ties aside), and data ops are bit-exact.
TEST(FragmentProgram, EveryBinary16InputForUnaryOps) {
    std::vector<Vec4> in(65536);
    for (uint32_t h = 0; h < 65536; ++h) {
        const double x = static_cast<double>(raster::decodeHalf(static_cast<uint16_t>(h)));
        in[h] = {x, x, x, x};
    }
    const char* progs[] = {
        "!!ARBfp1.0\nTEMP r;\nRCP r.x, fragment.texcoord[0].x;\nRSQ r.y, fragment.texcoord[0].x;\n"
        "EX2 r.z, fragment.texcoord[0].x;\nLG2 r.w, fragment.texcoord[0].x;\nMOV result.color, "
        "r;\nEND\n",
        "!!ARBfp1.0\nTEMP r;\nSIN r.x, fragment.texcoord[0].x;\nCOS r.y, fragment.texcoord[0].x;\n"
        "FLR r.z, fragment.texcoord[0];\nFRC r.w, fragment.texcoord[0];\nMOV result.color, "
        "r;\nEND\n"};
    std::function<double(double)> refs[2][4] = {
        {[](double x) { return 1.0 / x; }, [](double x) { return 1.0 / std::sqrt(std::fabs(x)); },
         [](double x) { return std::exp2(x); },
         [](double x) { return x == 0 ? -kInf : (x < 0 ? kNaN : std::log2(x)); }},
        {[](double x) { return std::sin(x); }, [](double x) { return std::cos(x); },
         [](double x) { return std::floor(x); },
         [](double x) {  // fp.frc = below_one: at most 1 − 2^-11
             const double v = x - std::floor(x);
             return v > 1 - 0x1p-11 ? 1 - 0x1p-11 : v;
         }}};
    for (int p = 0; p < 2; ++p) {
        const LaneRun r = runLanes(makeStage(progs[p], FpArith::Binary16), in);
        int bad = 0;
        for (uint32_t h = 0; h < 65536 && bad < 10; ++h)
            for (int c = 0; c < 4; ++c) {
                const double ref = refs[p][c](in[h][0]);
                const bool exact = p == 1 && c >= 2;
                const bool ok =
                    exact ? sameValue(r.color[h][size_t(c)], quantize(FpArith::Binary16, ref))
                          : matchesApprox(FpArith::Binary16, r.color[h][size_t(c)], ref);
                if (!ok) {
                    ++bad;
                    ADD_FAILURE() << "program " << p << " comp " << c << " h=0x" << std::hex << h
                                  << std::dec << " x=" << in[h][0] << " got "
                                  << r.color[h][size_t(c)] << " ref " << ref;
                }
            }
    }
}

// fp24: every mantissa of the binades [1, 2) and [2^-62, 2^-61) (the smallest normals) and
// every exponent, for ADD/MUL rounding against the exact sum/product rounded by encodeFp24.
TEST(FragmentProgram, Fp24RoundingOverWholeBinades) {
    std::vector<Vec4> a, b;
    for (uint32_t m = 0; m < 65536; ++m) {
        const double x = 1.0 + m / 65536.0;
        const double y = 0x1p-62 * (1.0 + m / 65536.0);
        a.push_back({x, x, y, x});
        b.push_back({0x1.00018p-3, x * 0.75, -0x1p-63, -1.0 - 0x1p-17});
    }
    for (int e = -62; e <= 63; ++e) {
        a.push_back({std::ldexp(1.5, e), std::ldexp(1.25, e), std::ldexp(1.0, e), 3.0});
        b.push_back({std::ldexp(1.0, e - 17), std::ldexp(1.75, e), -std::ldexp(0.5, e), 0.0});
    }
    const auto add = makeStage(
        "!!ARBfp1.0\nADD result.color, fragment.texcoord[0], fragment.texcoord[1];\nEND\n",
        FpArith::Fp24);
    const auto mul = makeStage(
        "!!ARBfp1.0\nMUL result.color, fragment.texcoord[0], fragment.texcoord[1];\nEND\n",
        FpArith::Fp24);
    const LaneRun ra = runLanes(add, a, b), rm = runLanes(mul, a, b);
    int bad = 0;
    for (size_t i = 0; i < a.size() && bad < 10; ++i)
        for (size_t c = 0; c < 4; ++c) {
            const double x = quantize(FpArith::Fp24, a[i][c]), y = quantize(FpArith::Fp24, b[i][c]);
            // Sums and products of two fp24 values are exact in binary64 here.
            const double s = static_cast<double>(raster::decodeFp24(raster::encodeFp24(x + y)));
            const double p = static_cast<double>(raster::decodeFp24(raster::encodeFp24(x * y)));
            if (!sameValue(ra.color[i][c], s) || !sameValue(rm.color[i][c], p)) {
                ++bad;
                ADD_FAILURE() << i << "," << c << ": " << x << " " << y << " add " << ra.color[i][c]
                              << " vs " << s << " mul " << rm.color[i][c] << " vs " << p;
            }
        }
}

TEST(FragmentProgram, SwizzleSwzXpdScsLitAndMasks) {
    for (FpArith a : kAllArith) {
        SCOPED_TRACE(fpArithName(a));
        const auto swz = makeStage(
            "!!ARBfp1.0\nSWZ result.color, fragment.texcoord[0], -w, 1, x, -0;\nEND\n", a);
        const Vec4 s = one(swz, {2, 8, 9, 3});
        EXPECT_EQ(s[0], -3.0);
        EXPECT_EQ(s[1], 1.0);
        EXPECT_EQ(s[2], 2.0);
        EXPECT_TRUE(sameValue(s[3], -0.0));
        const auto sw =
            makeStage("!!ARBfp1.0\nMOV result.color, -fragment.texcoord[0].yzzx;\nEND\n", a);
        const Vec4 y = one(sw, {2, 8, 9, 0});
        EXPECT_EQ(y[0], -8.0);
        EXPECT_EQ(y[2], -9.0);
        EXPECT_TRUE(sameValue(y[3], -2.0));
        const auto rgba =
            makeStage("!!ARBfp1.0\nMOV result.color.ra, fragment.texcoord[0].bgra;\nEND\n", a);
        const Vec4 z = one(rgba, {1, 2, 3, 4});
        EXPECT_EQ(z[0], 3.0);
        EXPECT_EQ(z[1], 0.0);  // masked: the unwritten default (0, 0, 0, 1)
        EXPECT_EQ(z[3], 4.0);
        // XPD leaves w, SCS leaves z and w unchanged.
        const auto xpd = makeStage(
            "!!ARBfp1.0\nTEMP r;\nMOV r, {5, 6, 7, 8};\nXPD r, fragment.texcoord[0], "
            "fragment.texcoord[1];\nSCS r.xy, fragment.texcoord[2].x;\nMOV result.color, r;\nEND\n",
            a);
        const Vec4 x = one(xpd, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 0});
        EXPECT_EQ(x[0], 1.0);  // cos 0
        EXPECT_EQ(x[1], 0.0);  // sin 0
        EXPECT_EQ(x[2], 1.0);  // (1,0,0) × (0,1,0) = (0,0,1)
        EXPECT_EQ(x[3], 8.0);
        const auto lit = makeStage("!!ARBfp1.0\nLIT result.color, fragment.texcoord[0];\nEND\n", a);
        const Vec4 l = one(lit, {0.5, 0.25, 0, 2});
        EXPECT_EQ(l[0], 1.0);
        EXPECT_EQ(l[1], 0.5);
        EXPECT_EQ(l[2], 0.0625);
        EXPECT_EQ(l[3], 1.0);
        EXPECT_EQ(one(lit, {-0.2, 0.9, 0, 10})[2], 0.0);
        EXPECT_EQ(one(lit, {0.5, 0.0, 0, 0})[2], 1.0);  // 0^0 = 1
    }
}

TEST(FragmentProgram, ParametersKilAndDepth) {
    FpEnvironment env;
    env.set(3, {0.25, 0.5, 2.0, -1.0});
    FragmentProgram prog = FragmentProgram::assemble(
        "!!ARBfp1.0\nPARAM e = program.env[3];\nPARAM l[2] = { program.local[0..1] };\n"
        "PARAM c = {1.5, -2};\nTEMP t;\nMAD t, fragment.texcoord[0], e, l[1];\n"
        "KIL fragment.texcoord[1];\nADD result.color, t, c;\nMOV result.depth.z, e.x;\nEND\n");
    prog.setLocal(1, {10, 20, 30, 40});
    const FragmentProgramStage stage(prog, env, knobs(FpArith::Binary32));
    EXPECT_TRUE(stage.writesDepth());
    const LaneRun r =
        runLanes(stage, {{1, 1, 1, 1}, {4, 4, 4, 4}}, {{0, 0, 0, 0}, {0, 0, -0.5, 0}});
    // (1·0.25+10+1.5, 1·0.5+20−2, 2+30+0, −1+40+1): c = {1.5, −2} is (1.5, −2, 0, 1).
    EXPECT_EQ(r.color[0], (Vec4{11.75, 18.5, 32.0, 40.0}));
    EXPECT_FALSE(r.killed[0]);
    EXPECT_TRUE(r.killed[1]);
    EXPECT_EQ(r.depth[0], 0.25);
    const VaryingSpec in = stage.inputs();
    EXPECT_EQ(in.groups, varyingBit(Varying::Tex0) | varyingBit(Varying::Tex1));
    EXPECT_EQ(in.linear, 0);
    EXPECT_EQ(in.projective, 0);
}

// TEX reads texels as ARB_fragment_program sees them: HILO16 (hi, lo, 1, 1), ALPHA
// (0, 0, 0, A), RGBA8 k/255; a unit bound to another target, or no texture, gives (0,0,0,1).
TEST(FragmentProgram, TextureFormatsAndIncompleteUnits) {
    raster::Texture hilo(raster::TexTarget::Tex2D, raster::TexFormat::HILO16, 1, 1);
    hilo.uploadFloat(std::vector<float>{0.25f, 0.75f});
    raster::Texture alpha(raster::TexTarget::Tex2D, raster::TexFormat::A8, 1, 1);
    alpha.uploadFloat(std::vector<float>{0.5f});
    raster::Texture vol(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8, 1, 1, 1);
    vol.uploadFloat(std::vector<float>{1, 0, 0, 1});
    raster::SamplerState ss;
    ss.minFilter = ss.magFilter = raster::TexFilter::Nearest;
    TextureAccess<double> tex;
    // Samplers derived for the combiners (the device's default): the stage still reads them
    // as a fragment program.
    tex.units[0] = {&hilo, raster::deriveSampler(hilo, ss, {})};
    tex.units[1] = {&alpha, raster::deriveSampler(alpha, ss, {})};
    tex.units[2] = {&vol, raster::deriveSampler(vol, ss, {})};
    const FragmentProgram prog = FragmentProgram::assemble(
        "!!ARBfp1.0\nTEMP a, b, c, d;\nTEX a, fragment.texcoord[0], texture[0], 2D;\n"
        "TEX b, fragment.texcoord[0], texture[1], 2D;\nTEX c, fragment.texcoord[0], texture[2], "
        "2D;\n"
        "TEX d, fragment.texcoord[0], texture[5], 1D;\n"
        "MAD a, b, {0, 0, 0, 10}, a;\nMAD a, c, 100, a;\nMAD result.color, d, 1000, a;\nEND\n");
    const FragmentProgramStage stage(prog, FpEnvironment{}, knobs(FpArith::Binary64));
    std::array<VpVec4, kFpAttribs> at{};
    at[3] = {0.5, 0.5, 0.5, 1};
    const FpOneResult r = runFragmentOnce(stage, at, tex);
    const double hi = 16384.0 / 65535.0, lo = 49151.0 / 65535.0;  // round(0.25·65535) = 16384
    // a = (hi, lo, 1, 1) + 10·(0,0,0,A) + 100·(0,0,0,1) (3D texture on a 2D fetch: incomplete)
    //   + 1000·(0,0,0,1) (no texture on unit 5).
    EXPECT_DOUBLE_EQ(r.color[0], hi);
    EXPECT_DOUBLE_EQ(r.color[1], lo);
    EXPECT_EQ(r.color[2], 1.0);
    EXPECT_DOUBLE_EQ(r.color[3], 1.0 + 10.0 * 128.0 / 255.0 + 100.0 + 1000.0);
}

// ---- through the Device ----------------------------------------------------------------

struct Quad {
    std::vector<float> pos{-1, -1, 0.5f, 1, 1, -1, 0.5f, 1, 1, 1, 0.5f, 1, -1, 1, 0.5f, 1};
    std::vector<float> col{1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    std::vector<float> tex;
    std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
    VertexArrays arrays() const {
        VertexArrays va;
        va.count = 4;
        va.set(kAttribPosition, pos.data(), 4);
        va.set(kAttribColor0, col.data(), 4);
        if (!tex.empty()) va.set(kAttribTex0, tex.data(), 4);
        return va;
    }
};

TEST(FragmentProgramDevice, PositionKilAndDepthThroughTheDevice) {
    Device dev(Profile::nv3x());
    dev.resize(16, 8);
    dev.clear({0, 0, 0, 0}, 1.0);
    raster::DepthTestState dt;
    dt.enabled = true;
    dt.func = raster::CompareFunc::Always;
    dt.writeMask = true;
    dev.setDepthTest(dt);
    // red = x_w/16, green = y_w/8 (pixel centres at half integers), KIL where x_w < 4,
    // depth = 0.125 + z/4 (z = 0.75 for the quad at NDC z = 0.5).
    const FragmentProgram prog = FragmentProgram::assemble(
        "!!ARBfp1.0\nPARAM s = {0.0625, 0.125, 0, 1};\nTEMP t;\n"
        "MUL result.color, fragment.position, s;\nADD t, fragment.position, {-4, 0, 0, 0};\n"
        "KIL t;\nMAD result.depth.z, fragment.position.z, 0.25, 0.125;\nEND\n");
    dev.setFragmentStage(
        std::make_shared<FragmentProgramStage>(prog, FpEnvironment{}, dev.profile().fp));
    Quad q;
    const DrawStats st = dev.draw(q.arrays(), q.idx);
    EXPECT_EQ(st.fragments, 128u);
    EXPECT_EQ(st.killedStage, 32u);
    const raster::Framebuffer& fb = dev.framebuffer();
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) {
            const uint8_t* c = fb.rgba8(x, y);
            if (x < 4) {
                EXPECT_EQ(c[0], 0) << x << "," << y;
                EXPECT_EQ(fb.depthAt(x, y), 1.0);
                continue;
            }
            EXPECT_EQ(c[0], raster::encodeUnorm8(static_cast<float>(x + 0.5) / 16.f)) << x;
            EXPECT_EQ(c[1], raster::encodeUnorm8(static_cast<float>(y + 0.5) / 8.f)) << y;
            EXPECT_NEAR(fb.depthAt(x, y), 0.125 + 0.75 / 4, 1e-7);
        }
}

std::string readProgram(const std::string& rel) {
    std::ifstream f(test::sourceDir() / rel);
    EXPECT_TRUE(f) << rel;
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// Kraus, Qiao & Ebert 2004 §4.2: the dithered 8-bit alpha of a flat quad has the mean a;
// plain quantization stores round(255a)/255 everywhere.
TEST(FragmentProgramDevice, AlphaDitheringKeepsTheMeanOfAFlatQuad) {
    const std::string src = readProgram("tetra/programs/dither_alpha.fp");
    constexpr int kN = 64;
    std::vector<float> noise(size_t(kN) * kN * 4);
    std::mt19937 rng(2004);
    for (float& v : noise) v = static_cast<float>(rng() & 0xFF) / 255.f;
    auto noiseTex = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D,
                                                      raster::TexFormat::RGBA8, kN, kN);
    noiseTex->uploadFloat(noise);
    raster::SamplerState ss;
    ss.minFilter = ss.magFilter = raster::TexFilter::Nearest;
    for (FpArith arith : {FpArith::Binary32, FpArith::Binary64}) {
        for (const double a : {0.3, 0.5 / 255.0, 0.1234567, 0.77, 200.5 / 255.0}) {
            SCOPED_TRACE(std::string(fpArithName(arith)) + " a=" + std::to_string(a));
            Profile p = Profile::nv3x();
            p.fp.arith = arith;
            Device dev(p);
            dev.resize(kN, kN);
            dev.clear({0, 0, 0, 0});
            dev.bindTexture(1, noiseTex, ss);
            FragmentProgram prog = FragmentProgram::assemble(src, "dither_alpha.fp");
            prog.setLocal(0, {1.0 / kN, 1.0 / kN, 0, 0});
            dev.setFragmentStage(
                std::make_shared<FragmentProgramStage>(prog, FpEnvironment{}, p.fp));
            Quad q;
            for (int v = 0; v < 4; ++v) q.tex.insert(q.tex.end(), {float(a), 0.f, 0.f, 1.f});
            dev.draw(q.arrays(), q.idx);
            double sum = 0;
            int lo = 0, hi = 0;
            const int k = static_cast<int>(std::floor(255.0 * static_cast<double>(float(a))));
            for (int y = 0; y < kN; ++y)
                for (int x = 0; x < kN; ++x) {
                    const int s = dev.framebuffer().rgba8(x, y)[3];
                    sum += s;
                    lo += s == k;
                    hi += s == k + 1;
                }
            EXPECT_EQ(lo + hi, kN * kN) << "only floor(255a) and floor(255a)+1 are stored";
            const double mean = sum / (kN * kN) / 255.0;
            EXPECT_NEAR(mean, a, 0.25 / 255.0);
            // Plain quantization would store round(255a) everywhere: its error is the
            // fraction's distance to the nearest integer.
            const double plain = std::floor(255.0 * a + 0.5) / 255.0;
            if (std::fabs(plain - a) > 0.3 / 255.0) {
                EXPECT_LT(std::fabs(mean - a), std::fabs(plain - a));
            }
        }
    }
}

TEST(FragmentProgramDevice, DependentLookupsAreIdenticalForAnyThreadCount) {
    auto tex3 = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D,
                                                  raster::TexFormat::RGBA8, 8, 8, 8);
    std::vector<float> v(8 * 8 * 8 * 4);
    std::mt19937 rng(5);
    for (float& x : v) x = static_cast<float>(rng() % 256) / 255.f;
    tex3->uploadFloat(v);
    const std::string src =
        "!!ARBfp1.0\nTEMP a, b;\nTEX a, fragment.texcoord[0], texture[0], 3D;\n"
        "MAD b, a, 0.5, fragment.texcoord[0];\nTEX b, b, texture[0], 3D;\n"
        "LRP result.color, a.w, b, a;\nEND\n";
    std::vector<uint8_t> ref;
    for (int threads : {1, 2}) {
        tbb::task_arena arena(threads);
        arena.execute([&] {
            Device dev(Profile::nv40());
            dev.resize(150, 130);
            dev.bindTexture(0, tex3);
            dev.setFragmentStage(std::make_shared<FragmentProgramStage>(
                FragmentProgram::assemble(src), FpEnvironment{}, dev.profile().fp));
            Quad q;
            q.tex = {0, 0, 0, 1, 1, 0, 0.3f, 1, 1, 1, 0.6f, 1, 0, 1, 1, 1};
            dev.draw(q.arrays(), q.idx);
            std::vector<uint8_t> img;
            for (int y = 0; y < 130; ++y)
                for (int x = 0; x < 150; ++x)
                    img.insert(img.end(), dev.framebuffer().rgba8(x, y),
                               dev.framebuffer().rgba8(x, y) + 4);
            if (ref.empty()) {
                ref = img;
            } else {
                EXPECT_EQ(img, ref) << threads << " threads";
            }
        });
    }
}

}  // namespace
}  // namespace tetrast::pipeline
