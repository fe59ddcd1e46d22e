// nvparse `!!RC1.0` register-combiner scripts → CombinerSetup (the grammar of nvparse's
// rc1.0_grammar.y / rc1.0_tokens.l from the NVIDIA SDK, re-implemented as a recursive-descent
// parser on the shared ProgramLexer). Register names: fog, col0, col1, spare0, spare1,
// tex0..tex3, const0, const1, zero, one, discard, with the component suffixes .rgb, .a, .b;
// final-only: final_product, color_sum. Semantics as nvparse's Validate():
//  * general-combiner inputs default to SIGNED_IDENTITY (`-x` SIGNED_NEGATE, expand(),
//    -expand(), half_bias(), -half_bias(), unsigned(), unsigned_invert()); final inputs to
//    UNSIGNED_IDENTITY;
//  * an unsuffixed register reads the portion's components (RGB / ALPHA), `.a` in an RGB
//    portion reads ALPHA, `.b` in an alpha portion reads BLUE; `one` is ZERO with the mapping
//    that yields the same value (1 → UNSIGNED_INVERT of 0, −1 → EXPAND_NORMAL of 0, ...);
//  * `reg = x;` is x·1, a single product leaves CD = 0·0, unused outputs are DISCARD;
//  * `out.rgb = color_sum * x` and `color_sum + x` are reordered so that color_sum is not A.
// Since NV_register_combiners 1.6 a dot product may be combined with mux()/sum(); we accept
// that (nvparse's grammar predates it).
#include <fmt/format.h>

#include <charconv>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/combiners.h"
#include "pipeline/front/program_lexer.h"

namespace tetrast::pipeline {
namespace {

enum class Chan : uint8_t { None, Rgb, Alpha, Blue };

struct RegRef {
    Token at;
    std::string name;  // as written, without suffix
    CombReg reg = CombReg::Zero;
    bool one = false;  // the `one` pseudo-register
    Chan chan = Chan::None;
};

struct Mapped {
    RegRef r;
    CombMapping mapping = CombMapping::SignedIdentity;
};

// The mapping of ZERO whose value equals mapping m applied to 1.
CombMapping mappingOfOne(CombMapping m) {
    switch (m) {
        case CombMapping::UnsignedIdentity:  // 1
        case CombMapping::ExpandNormal:      // 2·1 − 1 = 1
        case CombMapping::SignedIdentity:
            return CombMapping::UnsignedInvert;
        case CombMapping::UnsignedInvert:
            return CombMapping::UnsignedIdentity;  // 0
        case CombMapping::ExpandNegate:            // −1
        case CombMapping::SignedNegate:
            return CombMapping::ExpandNormal;  // 2·0 − 1
        case CombMapping::HalfBiasNormal:
            return CombMapping::HalfBiasNegate;  // ½ = −0 + ½
        case CombMapping::HalfBiasNegate:
            return CombMapping::HalfBiasNormal;  // −½ = 0 − ½
    }
    return m;
}

class RcParser {
  public:
    RcParser(std::string_view text, const std::string& file, size_t start)
        : lex_(text, file, start) {}

    CombinerSetup parse() {
        setup_ = CombinerSetup{};
        std::array<bool, 2> globalSet{false, false};
        while (lex_.peek().is("const0") || lex_.peek().is("const1")) {
            const Token t = lex_.peek();
            const int which = t.text == "const0" ? 0 : 1;
            if (globalSet[size_t(which)]) lex_.fail(t, "global constant set twice");
            globalSet[size_t(which)] = true;
            (which ? setup_.constant1 : setup_.constant0) = constDecl();
        }
        int stages = 0;
        std::array<std::array<bool, 2>, kMaxGeneralCombiners> localSet{};
        bool anyLocal = false;
        while (lex_.peek().is('{')) {
            const Token open = lex_.next();
            if (stages == kMaxGeneralCombiners)
                lex_.fail(open,
                          fmt::format("more than {} general combiners", kMaxGeneralCombiners));
            GeneralCombiner& g = setup_.general[size_t(stages)];
            while (lex_.peek().is("const0") || lex_.peek().is("const1")) {
                const Token t = lex_.peek();
                const int which = t.text == "const0" ? 0 : 1;
                if (localSet[size_t(stages)][size_t(which)])
                    lex_.fail(t, "local constant set twice");
                localSet[size_t(stages)][size_t(which)] = true;
                anyLocal = true;
                (which ? g.constant1 : g.constant0) = constDecl();
            }
            bool seen[2] = {false, false};
            int portions = 0;
            while (lex_.peek().is("rgb") || lex_.peek().is("alpha")) {
                const Token t = lex_.next();
                const bool alpha = t.text == "alpha";
                if (seen[alpha]) lex_.fail(t, "portion declared twice");
                seen[alpha] = true;
                (alpha ? g.alpha : g.rgb) = portion(alpha);
                ++portions;
            }
            if (portions == 0) lex_.fail(lex_.peek(), "expected 'rgb {' or 'alpha {'");
            for (int a = 0; a < 2; ++a)
                if (!seen[a]) (a ? g.alpha : g.rgb) = zeroPortion(a != 0);
            lex_.expect('}', "'}' closing the general combiner");
            ++stages;
        }
        if (stages == 0) {  // nvparse: a zeroed-out general combiner 0
            setup_.general[0].rgb = zeroPortion(false);
            setup_.general[0].alpha = zeroPortion(true);
            stages = 1;
        }
        setup_.numGeneral = stages;
        if (anyLocal) {
            setup_.perStageConstants = true;
            for (int s = 0; s < stages; ++s) {
                GeneralCombiner& g = setup_.general[size_t(s)];
                if (!localSet[size_t(s)][0]) g.constant0 = setup_.constant0;
                if (!localSet[size_t(s)][1]) g.constant1 = setup_.constant1;
            }
        }
        finalCombiner();
        if (lex_.peek().kind != TokenKind::EndOfInput) {
            if (lex_.peek().is("const0") || lex_.peek().is("const1") || lex_.peek().is('{'))
                lex_.fail(lex_.peek(),
                          "constants and general combiners come before the final combiner");
            lex_.fail(lex_.peek(), "unexpected text after the final combiner");
        }
        return setup_;
    }

  private:
    double number() {
        bool neg = false;
        if (lex_.accept('-')) {
            neg = true;
        } else {
            lex_.accept('+');
        }
        const Token t = lex_.peek();
        if (t.kind != TokenKind::Number) lex_.fail(t, "expected a number");
        lex_.next();
        double v = 0;
        const auto r = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
        if (r.ec != std::errc() || r.ptr != t.text.data() + t.text.size())
            lex_.fail(t, "not a number");
        return neg ? -v : v;
    }

    // const0 = (r, g, b, a);
    std::array<double, 4> constDecl() {
        lex_.next();
        lex_.expect('=', "'=' after the constant name");
        lex_.expect('(', "'(' starting the constant value");
        std::array<double, 4> v{};
        for (int i = 0; i < 4; ++i) {
            if (i) lex_.expect(',', "',' between the four constant components");
            v[size_t(i)] = number();
        }
        lex_.expect(')', "')' after the four constant components");
        lex_.expect(';', "';'");
        return v;
    }

    // name[.rgb|.a|.b]
    RegRef reg(std::string_view what) {
        RegRef r;
        r.at = lex_.peek();
        if (r.at.kind != TokenKind::Identifier) lex_.fail(r.at, fmt::format("expected {}", what));
        lex_.next();
        r.name = std::string(r.at.text);
        r.one = r.name == "one";  // ZERO read through a mapping that yields 1 (mappingOfOne)
        const std::optional<CombReg> named =
            r.one ? std::optional(CombReg::Zero) : kCombRegNvparseNames.parse(r.name);
        if (!named)
            lex_.fail(r.at, fmt::format("unknown register (expected {}: fog, col0, col1, spare0, "
                                        "spare1, tex0..tex3, const0, const1, zero, one, discard)",
                                        what));
        r.reg = *named;
        // A component suffix is written without spaces: `tex0.a` (`tex0 . a` is a dot product).
        const Token dot = lex_.peek();
        if (dot.is('.') && ProgramLexer::adjacent(r.at, dot) && r.reg != CombReg::EfProduct &&
            r.reg != CombReg::Spare0PlusSecondary && r.reg != CombReg::Discard) {
            ProgramLexer probe = lex_;
            probe.next();
            const Token suffix = probe.peek();
            if (suffix.kind == TokenKind::Identifier && ProgramLexer::adjacent(dot, suffix) &&
                (suffix.text == "rgb" || suffix.text == "a" || suffix.text == "b")) {
                lex_.next();
                lex_.next();
                r.chan = suffix.text == "rgb" ? Chan::Rgb
                         : suffix.text == "a" ? Chan::Alpha
                                              : Chan::Blue;
            }
        }
        return r;
    }

    // A register as a general-combiner input, with its mapping.
    Mapped generalMapped() {
        Mapped m;
        const bool neg = lex_.accept('-');
        const Token t = lex_.peek();
        auto wrapped = [&](CombMapping pos, CombMapping negated) {
            lex_.next();
            lex_.expect('(', "'('");
            m.r = reg("a register");
            lex_.expect(')', "')'");
            m.mapping = neg ? negated : pos;
        };
        if (t.is("expand")) {
            wrapped(CombMapping::ExpandNormal, CombMapping::ExpandNegate);
        } else if (t.is("half_bias")) {
            wrapped(CombMapping::HalfBiasNormal, CombMapping::HalfBiasNegate);
        } else if (t.is("unsigned") || t.is("unsigned_invert")) {
            if (neg) lex_.fail(t, "'-' cannot be applied to unsigned() or unsigned_invert()");
            const CombMapping mp =
                t.is("unsigned") ? CombMapping::UnsignedIdentity : CombMapping::UnsignedInvert;
            wrapped(mp, mp);
        } else {
            m.r = reg("a register");
            m.mapping = neg ? CombMapping::SignedNegate : CombMapping::SignedIdentity;
        }
        return m;
    }

    CombInput generalInput(const Mapped& m, bool alpha) {
        const RegRef& r = m.r;
        if (r.reg == CombReg::Discard) lex_.fail(r.at, "reading from discard");
        if (r.reg == CombReg::EfProduct || r.reg == CombReg::Spare0PlusSecondary)
            lex_.fail(r.at, "final register used in general combiner");
        CombInput in;
        in.reg = r.reg;
        in.mapping = r.one ? mappingOfOne(m.mapping) : m.mapping;
        Chan c = r.chan == Chan::None ? (alpha ? Chan::Alpha : Chan::Rgb) : r.chan;
        if (!alpha && c == Chan::Blue) lex_.fail(r.at, "blue register used in rgb portion");
        if (alpha && c == Chan::Rgb) lex_.fail(r.at, "rgb register used in alpha portion");
        if (r.reg == CombReg::Fog && c == Chan::Alpha)
            lex_.fail(r.at,
                      "fog.a is a final-combiner register (general combiners read fog.rgb "
                      "or fog.b)");
        in.usage = c == Chan::Rgb     ? CombUsage::Rgb
                   : c == Chan::Alpha ? CombUsage::Alpha
                                      : CombUsage::Blue;
        return in;
    }

    CombReg outputReg(const RegRef& r, bool alpha) {
        if (r.reg == CombReg::Discard) return CombReg::Discard;
        const bool writable = r.reg == CombReg::Primary || r.reg == CombReg::Secondary ||
                              r.reg == CombReg::Spare0 || r.reg == CombReg::Spare1 ||
                              r.reg == CombReg::Texture0 || r.reg == CombReg::Texture1 ||
                              r.reg == CombReg::Texture2 || r.reg == CombReg::Texture3;
        if (!writable) lex_.fail(r.at, "writing to a read-only register");
        if (r.chan != Chan::None && r.chan != (alpha ? Chan::Alpha : Chan::Rgb))
            lex_.fail(r.at,
                      fmt::format("an {} portion writes the {} components", alpha ? "alpha" : "rgb",
                                  alpha ? "alpha (.a)" : "rgb (.rgb)"));
        return r.reg;
    }

    CombPortion zeroPortion(bool alpha) {
        CombPortion p;
        const CombUsage u = alpha ? CombUsage::Alpha : CombUsage::Rgb;
        p.a = p.b = p.c = p.d = {CombReg::Zero, CombMapping::UnsignedIdentity, u};
        return p;
    }

    // rgb { ops [bias/scale] }
    CombPortion portion(bool alpha) {
        lex_.expect('{', alpha ? "'{' after alpha" : "'{' after rgb");
        CombPortion p = zeroPortion(alpha);
        const CombUsage u = alpha ? CombUsage::Alpha : CombUsage::Rgb;
        int products = 0;
        bool haveSum = false;
        std::vector<std::pair<CombReg, Token>> outs;
        for (;;) {
            const Token t = lex_.peek();
            if (t.is('}') || isBiasScale(t)) break;
            if (t.kind != TokenKind::Identifier)
                lex_.fail(t, "expected 'register = ...;', a scale/bias or '}'");
            if (haveSum) lex_.fail(t, "mux() or sum() must be the last operation of a portion");
            const RegRef dst = reg("an output register");
            const CombReg out = outputReg(dst, alpha);
            lex_.expect('=', "'='");
            if (lex_.peek().is("mux") || lex_.peek().is("sum")) {
                const Token op = lex_.next();
                if (products != 2) lex_.fail(op, "mux() and sum() need two products before them");
                lex_.expect('(', "'('");
                lex_.expect(')', "')'");
                p.mux = op.text == "mux";
                p.sumOutput = out;
                haveSum = true;
            } else {
                if (products == 2) lex_.fail(dst.at, "a portion has at most two products (AB, CD)");
                const Mapped x = generalMapped();
                CombInput a = generalInput(x, alpha), b;
                bool dot = false;
                if (lex_.peek().is('*') || lex_.peek().is('.')) {
                    const Token op = lex_.next();
                    dot = op.is('.');
                    if (dot && alpha) lex_.fail(op, "dot used in alpha portion");
                    b = generalInput(generalMapped(), alpha);
                } else {
                    b = {CombReg::Zero, CombMapping::UnsignedInvert, u};  // x·1
                }
                if (products == 0) {
                    p.a = a;
                    p.b = b;
                    p.abDot = dot;
                    p.abOutput = out;
                } else {
                    p.c = a;
                    p.d = b;
                    p.cdDot = dot;
                    p.cdOutput = out;
                }
                ++products;
            }
            if (out != CombReg::Discard)
                for (const auto& [o, at] : outs)
                    if (o == out) lex_.fail(dst.at, "writing to same register twice");
            outs.emplace_back(out, dst.at);
            lex_.expect(';', "';'");
        }
        if (products == 0) lex_.fail(lex_.peek(), "a portion needs at least one operation");
        if (isBiasScale(lex_.peek())) {
            const Token t = lex_.next();
            lex_.expect('(', "'('");
            lex_.expect(')', "')'");
            lex_.expect(';', "';'");
            if (t.text == "bias_by_negative_one_half_scale_by_two") {
                p.bias = CombBias::MinusHalf;
                p.scale = CombScale::Two;
            } else if (t.text == "bias_by_negative_one_half") {
                p.bias = CombBias::MinusHalf;
            } else if (t.text == "scale_by_one_half") {
                p.scale = CombScale::Half;
            } else if (t.text == "scale_by_two") {
                p.scale = CombScale::Two;
            } else {
                p.scale = CombScale::Four;
            }
        }
        lex_.expect('}', "'}' closing the portion (a scale/bias comes last)");
        return p;
    }

    static bool isBiasScale(const Token& t) {
        return t.is("bias_by_negative_one_half_scale_by_two") ||
               t.is("bias_by_negative_one_half") || t.is("scale_by_one_half") ||
               t.is("scale_by_two") || t.is("scale_by_four");
    }

    // Final-combiner input: reg | unsigned(reg) | unsigned_invert(reg).
    struct FinalIn {
        CombInput in;
        Token at;
    };
    FinalIn finalMapped(bool forG) {
        FinalIn f;
        f.at = lex_.peek();
        CombMapping m = CombMapping::UnsignedIdentity;
        RegRef r;
        if (f.at.is("unsigned") || f.at.is("unsigned_invert")) {
            m = f.at.is("unsigned") ? CombMapping::UnsignedIdentity : CombMapping::UnsignedInvert;
            lex_.next();
            lex_.expect('(', "'('");
            r = reg("a register");
            lex_.expect(')', "')'");
        } else {
            if (f.at.is('-') || f.at.is("expand") || f.at.is("half_bias"))
                lex_.fail(f.at,
                          "the final combiner maps inputs only with unsigned() or "
                          "unsigned_invert()");
            r = reg("a register");
        }
        if (r.reg == CombReg::Discard) lex_.fail(r.at, "reading from discard");
        f.in.reg = r.reg;
        f.in.mapping = m;
        if (r.one)
            f.in.mapping = m == CombMapping::UnsignedIdentity ? CombMapping::UnsignedInvert
                                                              : CombMapping::UnsignedIdentity;
        const Chan c = r.chan == Chan::None ? (forG ? Chan::Alpha : Chan::Rgb) : r.chan;
        if (forG && c == Chan::Rgb) lex_.fail(r.at, "rgb register used in final alpha");
        if (!forG && c == Chan::Blue) lex_.fail(r.at, "blue register used in final rgb or product");
        f.in.usage = c == Chan::Rgb     ? CombUsage::Rgb
                     : c == Chan::Alpha ? CombUsage::Alpha
                                        : CombUsage::Blue;
        return f;
    }

    void finalCombiner() {
        bool haveProduct = false, haveClamp = false, haveRgb = false, haveAlpha = false;
        FinalCombiner& f = setup_.final;
        const CombInput zero{CombReg::Zero, CombMapping::UnsignedIdentity, CombUsage::Rgb};
        const CombInput one{CombReg::Zero, CombMapping::UnsignedInvert, CombUsage::Rgb};
        f.a = f.b = f.c = f.d = f.e = f.f = zero;
        f.g = {CombReg::Zero, CombMapping::UnsignedIdentity, CombUsage::Alpha};
        std::optional<Token> efUse, rgbAt;
        auto noteEf = [&](const FinalIn& x) {
            if (x.in.reg == CombReg::EfProduct && !efUse) efUse = x.at;
        };
        for (;;) {
            const Token t = lex_.peek();
            if (t.is("clamp_color_sum")) {
                if (haveClamp) lex_.fail(t, "clamp_color_sum() given twice");
                if (haveRgb || haveAlpha)
                    lex_.fail(t, "clamp_color_sum() comes before out.rgb / out.a");
                lex_.next();
                lex_.expect('(', "'('");
                lex_.expect(')', "')'");
                lex_.expect(';', "';'");
                haveClamp = true;
                setup_.colorSumClamp = true;
            } else if (t.is("final_product")) {
                if (haveProduct) lex_.fail(t, "final_product set twice");
                if (haveRgb || haveAlpha)
                    lex_.fail(t, "final_product = ... comes before out.rgb / out.a");
                lex_.next();
                lex_.expect('=', "'='");
                const FinalIn e = finalMapped(false);
                lex_.expect('*', "'*' (final_product = e * f)");
                const FinalIn fv = finalMapped(false);
                for (const FinalIn* x : {&e, &fv})
                    if (x->in.reg == CombReg::EfProduct ||
                        x->in.reg == CombReg::Spare0PlusSecondary)
                        lex_.fail(x->at, "invalid input register for final_product");
                lex_.expect(';', "';'");
                f.e = e.in;
                f.f = fv.in;
                haveProduct = true;
            } else if (t.is("out")) {
                lex_.next();
                const Token dot = lex_.expect('.', "'.rgb' or '.a' after out");
                const Token which = lex_.expectIdentifier("'rgb' or 'a' after out.");
                if (!ProgramLexer::adjacent(t, dot) || !ProgramLexer::adjacent(dot, which) ||
                    (which.text != "rgb" && which.text != "a"))
                    lex_.fail(which, "expected out.rgb or out.a");
                lex_.expect('=', "'='");
                if (which.text == "a") {
                    if (haveAlpha) lex_.fail(t, "out.a set twice");
                    const FinalIn g = finalMapped(true);
                    if (g.in.reg == CombReg::EfProduct || g.in.reg == CombReg::Spare0PlusSecondary)
                        lex_.fail(g.at, "invalid input register for final alpha");
                    f.g = g.in;
                    haveAlpha = true;
                } else {
                    if (haveRgb) lex_.fail(t, "out.rgb set twice");
                    rgbAt = t;
                    rgbExpression(f, zero, one, noteEf);
                    haveRgb = true;
                }
                lex_.expect(';', "';'");
            } else {
                break;
            }
        }
        if (!haveRgb && !haveAlpha)
            lex_.fail(lex_.peek(),
                      "expected the final combiner (out.rgb = ...; and/or out.a = ...;)");
        if (efUse && !haveProduct) lex_.fail(*efUse, "final_product used but not set");
        // nvparse reorders `color_sum * x` and `color_sum + x` so that color_sum is not A.
        auto isZeroId = [](const CombInput& in) {
            return in.reg == CombReg::Zero && in.mapping == CombMapping::UnsignedIdentity;
        };
        if (f.a.reg == CombReg::Spare0PlusSecondary && f.b.reg != CombReg::Spare0PlusSecondary &&
            isZeroId(f.c))
            std::swap(f.a, f.b);
        if (f.a.reg == CombReg::Spare0PlusSecondary && f.b.reg == CombReg::Zero &&
            f.b.mapping == CombMapping::UnsignedInvert && isZeroId(f.c) &&
            f.d.reg != CombReg::Spare0PlusSecondary)
            std::swap(f.a, f.d);
        if (f.a.reg == CombReg::Spare0PlusSecondary)
            lex_.fail(*rgbAt, "color_sum cannot be the lerp factor A of out.rgb");
    }

    template <class NoteEf>
    void rgbExpression(FinalCombiner& f, const CombInput& zero, const CombInput& one,
                       NoteEf noteEf) {
        auto term = [&]() {
            const FinalIn x = finalMapped(false);
            noteEf(x);
            return x.in;
        };
        auto lerp = [&]() {
            lex_.next();
            lex_.expect('(', "'(' after lerp");
            f.a = term();
            lex_.expect(',', "','");
            f.b = term();
            lex_.expect(',', "','");
            f.c = term();
            lex_.expect(')', "')'");
        };
        if (lex_.peek().is("lerp")) {  // lerp(a, b, c) [+ d]
            lerp();
            f.d = lex_.accept('+') ? term() : zero;
            return;
        }
        const CombInput x = term();
        if (lex_.accept('*')) {  // x * y [+ d]
            f.a = x;
            f.b = term();
            f.c = zero;
            f.d = lex_.accept('+') ? term() : zero;
        } else if (lex_.accept('+')) {
            if (lex_.peek().is("lerp")) {  // d + lerp(a, b, c)
                lerp();
                f.d = x;
            } else {  // x + y = x·1 + (1 − x)·0 + y
                f.a = x;
                f.b = one;
                f.c = zero;
                f.d = term();
            }
        } else {  // x
            f.a = f.b = f.c = zero;
            f.d = x;
        }
    }

    ProgramLexer lex_;
    CombinerSetup setup_;
};

}  // namespace

CombinerSetup parseRegisterCombiners(std::string_view source, const std::string& fileName) {
    std::string text(source);
    const size_t unterminated = blankCComments(text);
    constexpr std::string_view kHeader = "!!RC1.0";
    if (text.compare(0, kHeader.size(), kHeader) != 0) {
        ProgramLexer lex(text, fileName, 0);
        lex.fail(lex.peek(), "a register combiner script starts with !!RC1.0");
    }
    if (unterminated != std::string::npos) failUnterminatedComment(text, unterminated, fileName);
    return RcParser(text, fileName, kHeader.size()).parse();
}

}  // namespace tetrast::pipeline
