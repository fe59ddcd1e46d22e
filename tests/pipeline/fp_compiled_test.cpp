// The compiled fragment-program routine (the default) against the generic interpreter (run
// when TextureAccess::generic is set, as the device's generic routine does): random
// programs over every opcode, swizzle, negation, write mask and _SAT, with aliased
// destinations, constants, locals, texture lookups and KIL, on random inputs with special
// values, at every register format and for both quad real types — bit for bit.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "fp_test_util.h"
#include "raster/texture.h"

namespace tetrast::pipeline {
namespace {

using namespace fptest;

// Random `!!ARBfp1.0` programs.  At most one fragment attribute and one parameter per
// instruction (the shape the kraus and dithering programs have), scalar sources for the
// scalar opcodes, at most three texture lookups (the indirection limit stays far away).
struct ProgramGen {
    std::mt19937_64 rng;
    explicit ProgramGen(uint64_t seed) : rng(seed) {}
    int pick(int n) { return static_cast<int>(rng() % uint64_t(n)); }
    bool coin(int percent) { return pick(100) < percent; }

    std::string swizzle(bool scalar) {
        static const char* kComp = "xyzw";
        if (scalar) return std::string(".") + kComp[pick(4)];
        switch (pick(4)) {
            case 0:
                return "";
            case 1:
                return std::string(".") + kComp[pick(4)];
            default: {
                std::string s = ".";
                for (int i = 0; i < 4; ++i) s += kComp[pick(4)];
                return s;
            }
        }
    }
    std::string mask() {
        if (coin(35)) return "";
        static const char* kMasks[] = {".x",  ".y",  ".z",   ".w",   ".xy",  ".xz", ".yw",
                                       ".zw", ".xw", ".xyz", ".xyw", ".yzw", ".xzw"};
        return kMasks[pick(13)];
    }
    // A source operand; `attr` / `param` say whether this instruction already used one.
    std::string source(bool scalar, bool& attr, bool& param) {
        std::string name;
        const int kind = pick(10);
        if (kind < 6 || (attr && param)) {
            name = fmt::format("t{}", pick(5));
        } else if ((kind < 8 && !attr) || param) {
            static const char* kAttr[] = {"fragment.texcoord[0]", "fragment.texcoord[1]",
                                          "fragment.texcoord[2]", "fragment.color",
                                          "fragment.position"};
            name = kAttr[pick(5)];
            attr = true;
        } else {
            static const char* kParam[] = {"c0", "c1", "loc", "{0.5, -2, 3, 0.25}", "{-0.0}"};
            name = kParam[pick(5)];
            param = true;
        }
        return fmt::format("{}{}{}", coin(25) ? "-" : "", name, swizzle(scalar));
    }
    std::string dest() {
        if (coin(12)) return fmt::format("result.color{}", mask());
        return fmt::format("t{}", pick(5)) + mask();
    }

    std::string program(bool textures) {
        std::string p =
            "!!ARBfp1.0\nTEMP t0, t1, t2, t3, t4;\nPARAM c0 = {1.5, -0.75, 1e-30, 65536};\n"
            "PARAM c1 = {0, -1, 3.25, 1e20};\nPARAM loc = program.local[2];\n";
        static const char* kVec1[] = {"MOV", "ABS", "FLR", "FRC"};
        static const char* kVec2[] = {"ADD", "SUB", "MUL", "MIN", "MAX", "SLT",
                                      "SGE", "DP3", "DP4", "DPH", "DST", "XPD"};
        static const char* kVec3[] = {"MAD", "LRP", "CMP"};
        static const char* kScalar1[] = {"RCP", "RSQ", "EX2", "LG2", "SIN", "COS", "SCS"};
        int texLeft = textures ? 3 : 0;
        const int count = 8 + pick(20);
        // Seed the temporaries from the inputs so that later instructions see real values.
        p += "MOV t0, fragment.texcoord[0];\nMOV t1, fragment.texcoord[1];\n"
             "MUL t2, fragment.texcoord[2], c0;\n";
        for (int i = 0; i < count; ++i) {
            bool attr = false, param = false;
            const std::string sat = coin(20) ? "_SAT" : "";
            const int kind = pick(textures ? 9 : 8);
            std::string line;
            if (kind == 0) {
                line = std::string(kVec1[pick(4)]) + sat + " " + dest() + ", " +
                       source(false, attr, param);
            } else if (kind <= 2) {
                line = std::string(kVec2[pick(12)]) + sat + " " + dest() + ", " +
                       source(false, attr, param) + ", " + source(false, attr, param);
            } else if (kind == 3) {
                line = std::string(kVec3[pick(3)]) + sat + " " + dest() + ", " +
                       source(false, attr, param) + ", " + source(false, attr, param) + ", " +
                       source(false, attr, param);
            } else if (kind == 4) {
                const char* op = kScalar1[pick(7)];
                std::string d = dest();
                if (std::string(op) == "SCS") d = fmt::format("t{}", pick(5)) + ".xy";
                line = std::string(op) + sat + " " + d + ", " + source(true, attr, param);
            } else if (kind == 5) {
                line = std::string("POW") + sat + " " + dest() + ", " + source(true, attr, param) +
                       ", " + source(true, attr, param);
            } else if (kind == 6) {
                static const char* kSel[] = {"x", "y", "z", "w", "0", "1"};
                std::string s = fmt::format("SWZ{} {}, t{}", sat, dest(), pick(5));
                for (int c = 0; c < 4; ++c)
                    s += std::string(", ") + (coin(30) ? "-" : "") + kSel[pick(6)];
                line = s;
            } else if (kind == 7) {
                line = std::string("LIT") + sat + " " + dest() + ", " + source(false, attr, param);
            } else if (texLeft > 0) {
                --texLeft;
                static const char* kTex[] = {"TEX", "TXP", "TXB"};
                const bool threeD = coin(50);
                line = std::string(kTex[pick(3)]) + sat + " " + dest() + ", " +
                       source(false, attr, param) +
                       (threeD ? ", texture[1], 3D" : ", texture[0], 2D");
            } else {
                line = "KIL " + source(false, attr, param);
            }
            p += line + ";\n";
        }
        // Sometimes a partial colour write: the compiled routine fills only the unwritten
        // components with (0, 0, 0, 1).
        p += fmt::format("MOV result.color{}, t{};\n", coin(50) ? mask() : "", pick(5));
        if (coin(30)) p += fmt::format("MOV result.depth.z, t{}.y;\n", pick(5));
        p += "END\n";
        return p;
    }
};

double randomValue(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    switch (rng() % 24) {
        case 0:
            return 0.0;
        case 1:
            return -0.0;
        case 2:
            return 1.0 / 0.0;
        case 3:
            return -1.0 / 0.0;
        case 4:
            return 0.0 / 0.0;
        case 5:
            return 1e-40;
        case 6:
            return u(rng) * 1e6;
        default:
            return u(rng);
    }
}

template <class Real>
void compareOnRandomInputs(const FragmentProgramStage& stage, const TextureAccess<Real>& texIn,
                           std::mt19937_64& rng, const std::string& src) {
    // Batches of 1..kQuadBatch quads, as the device forms them.
    for (int rep = 0; rep < 4; ++rep) {
        const size_t nq = 1 + rng() % size_t(kQuadBatch);
        std::vector<FragmentQuad<Real>> quads(nq);
        for (FragmentQuad<Real>& q : quads) {
            q.mask = 0xF;
            for (int k = 0; k < 4; ++k) {
                for (int c = 0; c < 4; ++c) {
                    q.pos[c][k] = static_cast<Real>(c < 2 ? double(rng() % 64) + 0.5
                                                          : std::abs(randomValue(rng)) * 0.5);
                    for (int g = 0; g < kVaryingGroups; ++g)
                        q.v[g][c][k] = static_cast<Real>(randomValue(rng));
                }
            }
        }
        std::vector<FragmentResult<Real>> a(nq), b(nq);
        TextureAccess<Real> tex = texIn;
        tex.setGeneric(true);
        stage.run(std::span<const FragmentQuad<Real>>(quads), tex,
                  std::span<FragmentResult<Real>>(a));
        tex.setGeneric(false);
        stage.run(std::span<const FragmentQuad<Real>>(quads), tex,
                  std::span<FragmentResult<Real>>(b));
        for (size_t q = 0; q < nq; ++q) {
            ASSERT_EQ(a[q].kill, b[q].kill) << src;
            for (int k = 0; k < 4; ++k) {
                const Real* ca[4] = {a[q].color.r, a[q].color.g, a[q].color.b, a[q].color.a};
                const Real* cb[4] = {b[q].color.r, b[q].color.g, b[q].color.b, b[q].color.a};
                for (int c = 0; c < 4; ++c)
                    ASSERT_TRUE(sameValue(double(ca[c][k]), double(cb[c][k])))
                        << src << "quad " << q << " lane " << k << " comp " << c << ": generic "
                        << double(ca[c][k]) << " compiled " << double(cb[c][k]);
                if (stage.writesDepth()) {
                    ASSERT_TRUE(sameValue(double(a[q].depth[k]), double(b[q].depth[k]))) << src;
                }
            }
        }
    }
}

// Every program head + body + tail, at every register format: the compiled routine against
// the generic interpreter on random inputs (one generator, seeded once, for all of them).
void compareBodies(const std::string& head, const std::vector<std::string>& bodies,
                   const std::string& tail, const TextureAccess<float>& texF,
                   const TextureAccess<double>& texD, uint64_t seed, const char* name) {
    std::mt19937_64 rng(seed);
    for (const std::string& body : bodies) {
        const std::string src = head + body + tail;
        SCOPED_TRACE(src);
        for (FpArith a : kAllArith) {
            FpEnvironment env;
            const FragmentProgramStage stage(FragmentProgram::assemble(src, name), env, knobs(a));
            SCOPED_TRACE(fpArithName(a));
            compareOnRandomInputs<float>(stage, texF, rng, src);
            compareOnRandomInputs<double>(stage, texD, rng, src);
            if (::testing::Test::HasFatalFailure()) return;
        }
    }
}

// `programs` random programs at every register format and both real types, compiled
// against generic, with the texture units of texF / texD.
void compareRandomPrograms(const TextureAccess<float>& texF, const TextureAccess<double>& texD,
                           int programs, uint64_t seed, FpMad mad = FpMad::Separate,
                           FpFrc frc = FpFrc::BelowOne) {
    ProgramGen gen(seed);
    std::mt19937_64 rng(seed * 5 + 1);
    int assembled = 0;
    for (int p = 0; p < programs; ++p) {
        const std::string src = gen.program(p % 3 != 0);
        for (FpArith a : kAllArith) {
            FpEnvironment env;
            FpLimits big{4096, 4096, 4096, 4096, 32, 1024, 12, 512, 512};
            FragmentProgram prog = FragmentProgram::assemble(src, "random.fp", big);
            prog.setLocal(2, {0.125, -3.5, 1e-8, 2.0});
            FragmentKnobs k = knobs(a);
            k.mad = mad;
            k.frc = frc;
            const FragmentProgramStage stage(prog, env, k);
            SCOPED_TRACE(fpArithName(a));
            compareOnRandomInputs<float>(stage, texF, rng, src);
            compareOnRandomInputs<double>(stage, texD, rng, src);
            if (::testing::Test::HasFatalFailure()) return;
        }
        ++assembled;
    }
    EXPECT_EQ(assembled, programs);
}

struct Textures {
    raster::Texture t2{raster::TexTarget::Tex2D, raster::TexFormat::RGBA8, 8, 4};
    raster::Texture t3{raster::TexTarget::Tex3D, raster::TexFormat::HILO16, 4, 4, 4};
    raster::SamplerState ss;
    Textures() {
        std::mt19937_64 r(7);
        std::vector<float> v2(8 * 4 * 4), v3(4 * 4 * 4 * 2);
        for (float& x : v2) x = float(r() % 256) / 255.0f;
        for (float& x : v3) x = float(r() % 65536) / 65535.0f;
        t2.uploadFloat(v2);
        t3.uploadFloat(v3);
        ss.minFilter = raster::TexFilter::Nearest;  // TXB picks between the two
        ss.magFilter = raster::TexFilter::Linear;
        ss.wrap = {raster::WrapMode::Repeat, raster::WrapMode::ClampToEdge,
                   raster::WrapMode::ClampToEdge};
    }
    // Unit 0: the 2D texture, unit 1: the 3D one.
    template <class Real>
    TextureAccess<Real> access() const {
        TextureAccess<Real> t;
        t.units[0] = {&t2, raster::deriveSampler(t2, ss, {})};
        t.units[1] = {&t3, raster::deriveSampler(t3, ss, {})};
        return t;
    }
};

TEST(FragmentProgramCompiled, EqualsTheGenericInterpreterOnRandomPrograms) {
    const Textures tx;
    const TextureAccess<float> texF = tx.access<float>();
    const TextureAccess<double> texD = tx.access<double>();
    compareRandomPrograms(texF, texD, 300, 2026);
}

// fp.mad = fused | wide and fp.frc = rounded: MAD, the dot products and FRC run `step` inside
// the compiled routine; the rest is compiled as usual.
TEST(FragmentProgramCompiled, EqualsTheGenericInterpreterUnderEveryMadAndFrcChoice) {
    const Textures tx;
    const TextureAccess<float> texF = tx.access<float>();
    const TextureAccess<double> texD = tx.access<double>();
    compareRandomPrograms(texF, texD, 40, 31, FpMad::Fused, FpFrc::Rounded);
    compareRandomPrograms(texF, texD, 40, 32, FpMad::Wide, FpFrc::BelowOne);
}

// The incomplete-texture rule on the compiled TEX / TXP: unit 0 holds the 3D texture the
// programs' 2D lookups do not match, unit 1 nothing.
TEST(FragmentProgramCompiled, EqualsTheGenericInterpreterWithIncompleteTextures) {
    const Textures tx;
    TextureAccess<float> texF;
    TextureAccess<double> texD;
    texF.units[0] = {&tx.t3, raster::deriveSampler(tx.t3, tx.ss, {})};
    texD.units[0] = {&tx.t3, texF.units[0].params};
    compareRandomPrograms(texF, texD, 60, 77);
}

// Two lookups with the same coordinates into two HILO16 units (the kraus lut=hilo shape): the
// compiled routine shares the filter setup when the samplers allow it
// (raster::sampleTrilinearHilo16Pair) and must equal the generic interpreter bit for bit —
// also where it must not share: the first lookup writes the coordinate register, the source
// operands differ in swizzle or negation, TXP, destinations overlapping each other or the
// source of the second, and (second table) a unit of another size.
TEST(FragmentProgramCompiled, EqualsTheGenericInterpreterOnPairedHiloLookups) {
    using raster::TexFormat;
    using raster::TexTarget;
    raster::Texture h0{TexTarget::Tex3D, TexFormat::HILO16, 5, 4, 3};
    raster::Texture h1{TexTarget::Tex3D, TexFormat::SIGNED_HILO16, 5, 4, 3};
    raster::Texture h2{TexTarget::Tex3D, TexFormat::HILO16, 4, 4, 3};
    std::mt19937_64 r(99);
    for (raster::Texture* t : {&h0, &h1, &h2}) {
        std::vector<float> v(t->texelCount() * 2);
        for (float& x : v) x = float(r() % 65536) / 65535.0f;
        t->uploadFloat(v);
    }
    raster::SamplerState ss;
    ss.minFilter = ss.magFilter = raster::TexFilter::Linear;
    ss.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
               raster::WrapMode::ClampToEdge};
    const std::string head =
        "!!ARBfp1.0\nTEMP t0, t1, t2;\nPARAM m = {0.75, 0.125, -0.5, 2};\n"
        "MAD t0, fragment.texcoord[0], m.x, m.y;\n";
    const std::string tail = "ADD t2, t1, t2;\nMOV result.color, t2;\nEND\n";
    const std::vector<std::string> bodies = {
        "TEX t1, t0, texture[0], 3D;\nTEX t2, t0, texture[1], 3D;\n",
        "TEX_SAT t1.xy, t0, texture[0], 3D;\nTEX t2.yw, t0, texture[1], 3D;\n",
        "TEX t1, -t0.yzxw, texture[1], 3D;\nTEX t2, -t0.yzxw, texture[0], 3D;\n",
        // the first writes the coordinates: must not share
        "TEX t0, t0, texture[0], 3D;\nTEX t2, t0, texture[1], 3D;\nMOV t1, t0;\n",
        "TEX t0.z, t0, texture[0], 3D;\nTEX t2, t0, texture[1], 3D;\nMOV t1, t0;\n",
        // the second writes the coordinates (may share), both write one register
        "TEX t1, t0, texture[0], 3D;\nTEX t0, t0, texture[1], 3D;\nMOV t2, t0;\n",
        "TEX t2.xz, t0, texture[0], 3D;\nTEX t2.zw, t0, texture[1], 3D;\nMOV t1, t0;\n",
        // different operands or units: no sharing
        "TEX t1, t0, texture[0], 3D;\nTEX t2, t0.yzxw, texture[1], 3D;\n",
        "TEX t1, t0, texture[0], 3D;\nTEX t2, -t0, texture[1], 3D;\n",
        "TEX t1, t0, texture[1], 3D;\nTEX t2, t0, texture[1], 3D;\n",
        "TXP t1, t0, texture[0], 3D;\nTXP t2, t0, texture[1], 3D;\n",
        "TEX t1, fragment.texcoord[1], texture[0], 3D;\n"
        "TEX t2, fragment.texcoord[1], texture[1], 3D;\n",
    };
    for (int table = 0; table < 2; ++table) {
        const raster::Texture& second = table == 0 ? h1 : h2;
        TextureAccess<float> texF;
        TextureAccess<double> texD;
        texF.units[0] = {&h0, raster::deriveSampler(h0, ss, {})};
        texF.units[1] = {&second, raster::deriveSampler(second, ss, {})};
        texD.units[0] = {&h0, texF.units[0].params};
        texD.units[1] = {&second, texF.units[1].params};
        EXPECT_EQ(raster::hilo16PairApplies(texF.units[0].params, texF.units[1].params),
                  table == 0);
        compareBodies(head, bodies, tail, texF, texD, 5 + uint64_t(table), "pair.fp");
        if (HasFatalFailure()) return;
    }
}

// The compiled routine computes only the components of a temporary some later instruction
// reads before overwriting them (temporaries die at END).  Programs with dead writes next to
// every way a component stays live: read by a later compiled instruction, fetched whole by a
// `step` instruction (LIT, XPD, DST, TXB, KIL read all four swizzled components), read by a
// scalar or dot product, partly overwritten, a whole instruction dead, lookups with dead
// components (the kraus lut=hilo shape) — bit for bit against the generic interpreter.
TEST(FragmentProgramCompiled, DeadTemporaryWritesAreSkippedWithoutChangingResults) {
    const Textures tx;
    const TextureAccess<float> texF = tx.access<float>();
    const TextureAccess<double> texD = tx.access<double>();
    const std::string head =
        "!!ARBfp1.0\nTEMP t0, t1, t2;\nPARAM m = {0.75, 0.125, -0.5, 2};\n"
        "MAD t0, fragment.texcoord[0], m.x, m.y;\n";
    const std::vector<std::string> bodies = {
        "TEX t1, t0, texture[1], 3D;\nTEX t2, t0, texture[1], 3D;\nMOV t1.zw, t2.xxxy;\n"
        "MUL result.color, t1, m;\n",
        "MUL t1, t0, m;\nMOV t1.x, m.w;\nLIT t2, t1;\nMOV result.color, t2;\n",
        "ADD t1, t0, m;\nMOV t1.xy, m;\nXPD t2, t1, t0;\nMOV result.color, t2;\n",
        "MUL t1, t0, m;\nMOV t1.xyz, m;\nDST t2, t1, t1;\nMOV result.color, t2;\n",
        "RCP t1.x, t0.x;\nRCP t1.x, t0.y;\nMOV result.color, t1.x;\n",
        "DP3 t1, t0, t0;\nMOV t1.yz, m;\nMOV result.color, t1;\n",
        "MUL t2, t0, m;\nMOV t2, m;\nKIL t0;\nMOV result.color, t2;\n",
        "MUL t2, -t0, m;\nKIL t2.wzyx;\nMOV t2, m;\nMOV result.color, t2;\n",
        "MUL t1, t0, m;\nRSQ t2.x, t1.w;\nMOV t1.w, m.x;\nADD result.color, t1, t2.x;\n",
        "MUL t1, t0, m;\nTXB t2, t1, texture[0], 2D;\nMOV t1, m;\nADD result.color, t1, t2;\n",
        "SUB t1, t0, m;\nMAD t1.xz, t1, t1, m;\nMOV t2.yw, t1;\nMOV t1, t0;\n"
        "MOV result.color, t2.wzyx;\n",
        "MUL t1, t0, m;\nMUL t1, t1.wzyx, t1;\nMOV result.color.xy, t1;\n",
        "TEX t1, t0, texture[0], 2D;\nMOV t1.xyzw, t0;\nMOV result.color, t1;\n",
    };
    compareBodies(head, bodies, "END\n", texF, texD, 404, "dead.fp");
}

// Copy propagation in the compiled routine: reads of a MOV / SWZ destination become reads of
// its source until either is written again, the copy goes when nothing reads its destination
// any more, and a final copy into result.color is replaced by reading its source.  Programs
// where that must stop: the source overwritten after the copy, the destination read by a
// lookup, KIL or a step instruction, partial and maybe-writes (XPD keeps w), chains, copies
// of constants and negated operands, _SAT (not a copy), the final source overwritten after
// the output copy — bit for bit against the generic interpreter.
TEST(FragmentProgramCompiled, CopyPropagationKeepsResults) {
    const Textures tx;
    const TextureAccess<float> texF = tx.access<float>();
    const TextureAccess<double> texD = tx.access<double>();
    const std::string head =
        "!!ARBfp1.0\nTEMP t0, t1, t2;\nPARAM m = {0.75, 0.125, -0.5, 2};\n"
        "MAD t0, fragment.texcoord[0], m.x, m.y;\n";
    const std::vector<std::string> bodies = {
        "MOV t1, t0;\nADD t0, t0, m;\nMOV result.color, t1;\n",
        "MOV t1, t0;\nMOV result.color, t1;\nMOV t1, m;\n",
        "MOV result.color, t0;\nADD t0, t0, m;\n",
        "MOV t1.xy, t0.yxzw;\nMOV t1.zw, m;\nXPD t1, t0, t1;\nMOV result.color, t1;\n",
        "MOV t1, t0;\nKIL -t1;\nMOV result.color, t1;\n",
        "MOV t1, -t0.wzyx;\nMUL t2, t1, t0;\nMOV result.color, t2;\n",
        "MOV result.color, t0;\nMOV result.color.x, m.y;\n",
        "SWZ t1, t0, x, -y, 0, 1;\nMUL result.color, t1, t1;\n",
        "MOV t1, fragment.texcoord[1];\nTEX t2, t1, texture[1], 3D;\nADD result.color, t1, t2;\n",
        "MOV t2, t0;\nMOV t0, m;\nMOV t1, t2;\nADD result.color, t1, t0;\n",
        "MOV_SAT t1, t0;\nMOV result.color, t1;\n",
        "MOV t1, t0;\nMOV t1.x, t1.y;\nMOV result.color, t1;\n",
        "MOV t1, t0;\nMOV t0.xy, t1.yxzw;\nMUL t2, t0, t1;\nMOV result.color, t2;\n",
        "TEX t1, t0, texture[1], 3D;\nTEX t2, t0, texture[0], 2D;\nMOV t1.zw, t2.xxxy;\n"
        "MUL t1, t1, m;\nMOV result.color, t1;\n",
        "MOV t1, t0;\nSCS t1.xy, t0.x;\nMOV result.color, t1;\n",
        "RCP t1.x, t0.x;\nMOV t2, t1.x;\nMOV result.color.yw, t2;\nMOV result.color.x, t1;\n",
    };
    compareBodies(head, bodies, "END\n", texF, texD, 505, "copy.fp");
}

// Components of result.color a program never writes are (0, 0, 0, 1) in both routines, also
// right after a program that wrote other values there on this thread (the register file is
// per thread and reused; the compiled routine fills only the unwritten components).
TEST(FragmentProgramCompiled, UnwrittenColourComponentsAreZeroZeroZeroOne) {
    FpEnvironment env;
    const FragmentProgramStage full(
        FragmentProgram::assemble("!!ARBfp1.0\nMOV result.color, {5, 6, 7, 8};\nEND\n"), env,
        knobs(FpArith::Binary32));
    const FragmentProgramStage partial(
        FragmentProgram::assemble("!!ARBfp1.0\nMOV result.color.y, {0, 2, 0, 0};\nEND\n"), env,
        knobs(FpArith::Binary32));
    std::vector<FragmentQuad<float>> quads(kQuadBatch);
    for (FragmentQuad<float>& q : quads) q.mask = 0xF;
    std::vector<FragmentResult<float>> res(kQuadBatch);
    for (bool generic : {false, true}) {
        TextureAccess<float> tex;
        tex.setGeneric(generic);
        full.run(std::span<const FragmentQuad<float>>(quads), tex,
                 std::span<FragmentResult<float>>(res));
        ASSERT_EQ(res[3].color.b[2], 7.0f);
        partial.run(std::span<const FragmentQuad<float>>(quads), tex,
                    std::span<FragmentResult<float>>(res));
        for (const FragmentResult<float>& r : res)
            for (int k = 0; k < 4; ++k) {
                EXPECT_EQ(r.color.r[k], 0.0f) << generic;
                EXPECT_EQ(r.color.g[k], 2.0f) << generic;
                EXPECT_EQ(r.color.b[k], 0.0f) << generic;
                EXPECT_EQ(r.color.a[k], 1.0f) << generic;
            }
    }
}

// Attributes load as roundTo(register format): for binary32 registers from float quads
// (the SSE2 path) every bit pattern — denormals of both signs flushed to a zero of their sign,
// NaN, Inf, normals — against the independent quantize(), at every register format, through
// the compiled routine and the generic interpreter, in every attribute component.
TEST(FragmentProgramCompiled, AttributeBitPatternsLoadAsTheFormatRoundsThem) {
    // The products by 1024 make an unflushed denormal input visible (a plain move would
    // flush it on the write).
    const std::string src =
        "!!ARBfp1.0\nTEMP t;\nMUL t, fragment.texcoord[1], {1024, 1024, 1024, 1024};\nMOV "
        "result.color.xy, "
        "t.wzyx;\nMUL result.color.zw, fragment.position.xxxy, {1024, 1024, 1024, 1024};\nEND\n";
    std::mt19937_64 rng(0xa77);
    const uint32_t special[] = {0x00000000u, 0x80000000u, 0x00000001u, 0x807FFFFFu,
                                0x00400000u, 0x00800000u, 0x80800000u, 0x7F800000u,
                                0xFF800000u, 0x7FC00000u, 0x7F7FFFFFu, 0x3F800000u};
    auto value = [&](uint64_t r) {
        return r % 3 == 0 ? raster::f32FromBits(special[(r >> 8) % 12])
                          : raster::f32FromBits(static_cast<uint32_t>(r >> 32) &
                                                (r % 3 == 1 ? 0x807FFFFFu : 0xFFFFFFFFu));
    };
    for (FpArith a : kAllArith) {
        FpEnvironment env;
        const FragmentProgramStage stage(FragmentProgram::assemble(src), env, knobs(a));
        for (int rep = 0; rep < 200; ++rep) {
            const size_t nq = 1 + size_t(rep) % size_t(kQuadBatch);
            std::vector<FragmentQuad<float>> quads(nq);
            for (FragmentQuad<float>& q : quads) {
                q.mask = 0xF;
                for (int c = 0; c < 4; ++c)
                    for (int k = 0; k < 4; ++k) {
                        q.v[4][c][k] = value(rng());  // texcoord[1]
                        q.pos[c][k] = value(rng());
                    }
            }
            for (bool generic : {false, true}) {
                TextureAccess<float> tex;
                tex.setGeneric(generic);
                std::vector<FragmentResult<float>> res(nq);
                stage.run(std::span<const FragmentQuad<float>>(quads), tex,
                          std::span<FragmentResult<float>>(res));
                for (size_t q = 0; q < nq; ++q)
                    for (int k = 0; k < 4; ++k) {
                        const float want[4] = {quads[q].v[4][3][k], quads[q].v[4][2][k],
                                               quads[q].pos[0][k], quads[q].pos[1][k]};
                        const float got[4] = {res[q].color.r[k], res[q].color.g[k],
                                              res[q].color.b[k], res[q].color.a[k]};
                        for (int c = 0; c < 4; ++c) {
                            const double w =
                                quantize(a, quantize(a, static_cast<double>(want[c])) * 1024.0);
                            ASSERT_TRUE(sameValue(static_cast<double>(got[c]),
                                                  static_cast<double>(static_cast<float>(w))))
                                << fpArithName(a) << (generic ? " generic" : " compiled")
                                << " comp " << c << std::hexfloat << ": in " << want[c] << " got "
                                << got[c];
                        }
                    }
            }
        }
    }
}

}  // namespace
}  // namespace tetrast::pipeline
