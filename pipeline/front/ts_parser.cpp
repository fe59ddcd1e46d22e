// nvparse `!!TS1.0` texture-shader scripts → TextureShaderSetup (grammar of nvparse's
// ts1.0_grammar.y: one instruction per texture unit, `;`-terminated; see texture_shader.h).
// Written on the shared ProgramLexer; C/C++ comments are blanked out first (blankCComments,
// keeping line and column positions), since the lexer knows only `#` comments.
#include <fmt/format.h>

#include <charconv>
#include <string>

#include "pipeline/front/program_lexer.h"
#include "pipeline/texture_shader.h"

namespace tetrast::pipeline {
namespace {

// A dot-product family: the op of each part (1of2/2of2 or 1of3..3of3).
struct Family {
    const char* name;
    int parts;
    TsOp op[3];
    bool constEye;  // the 1of3 form takes ex, ey, ez after the mapped variable
};
constexpr Family kFamilies[] = {
    {"dot_product_2d", 2, {TsOp::DotProduct, TsOp::DotProductTexture2D, TsOp::None}, false},
    {"dot_product_rectangle",
     2,
     {TsOp::DotProduct, TsOp::DotProductTextureRectangle, TsOp::None},
     false},
    {"dot_product_depth_replace",
     2,
     {TsOp::DotProduct, TsOp::DotProductDepthReplace, TsOp::None},
     false},
    {"dot_product_3d", 3, {TsOp::DotProduct, TsOp::DotProduct, TsOp::DotProductTexture3D}, false},
    {"dot_product_cube_map",
     3,
     {TsOp::DotProduct, TsOp::DotProduct, TsOp::DotProductTextureCubeMap},
     false},
    {"dot_product_reflect_cube_map_eye_from_qs",
     3,
     {TsOp::DotProduct, TsOp::DotProduct, TsOp::DotProductReflectCubeMap},
     false},
    {"dot_product_reflect_cube_map_const_eye",
     3,
     {TsOp::DotProduct, TsOp::DotProduct, TsOp::DotProductConstEyeReflectCubeMap},
     true},
    {"dot_product_cube_map_and_reflect_cube_map_eye_from_qs",
     3,
     {TsOp::DotProduct, TsOp::DotProductDiffuseCubeMap, TsOp::DotProductReflectCubeMap},
     false},
    {"dot_product_cube_map_and_reflect_cube_map_const_eye",
     3,
     {TsOp::DotProduct, TsOp::DotProductDiffuseCubeMap, TsOp::DotProductConstEyeReflectCubeMap},
     true},
};

struct Simple {
    const char* name;
    TsOp op;
};
constexpr Simple kNoArgs[] = {
    {"nop", TsOp::None},
    {"texture_1d", TsOp::Texture1D},
    {"texture_2d", TsOp::Texture2D},
    {"texture_rectangle", TsOp::TextureRectangle},
    {"texture_3d", TsOp::Texture3D},
    {"texture_cube_map", TsOp::TextureCubeMap},
    {"pass_through", TsOp::PassThrough},
};
struct Offset {
    const char* name;
    TsOp op;
    bool scale;
};
constexpr Offset kOffsets[] = {
    {"offset_2d", TsOp::OffsetTexture2D, false},
    {"offset_2d_scale", TsOp::OffsetTexture2DScale, true},
    {"offset_rectangle", TsOp::OffsetTextureRectangle, false},
    {"offset_rectangle_scale", TsOp::OffsetTextureRectangleScale, true},
    {"offset_projective_2d", TsOp::OffsetProjectiveTexture2D, false},
    {"offset_projective_2d_scale", TsOp::OffsetProjectiveTexture2DScale, true},
    {"offset_projective_rectangle", TsOp::OffsetProjectiveTextureRectangle, false},
    {"offset_projective_rectangle_scale", TsOp::OffsetProjectiveTextureRectangleScale, true},
};

class TsParser {
  public:
    TsParser(std::string_view text, const std::string& file, size_t start, int maxStages)
        : lex_(text, file, start), maxStages_(maxStages) {}

    TextureShaderSetup parse() {
        int stage = 0;
        // Open dot-product family: which, the next part expected, and its first token.
        const Family* open = nullptr;
        int nextPart = 0;
        Token openTok;
        while (lex_.peek().kind != TokenKind::EndOfInput) {
            const Token name = lex_.expectIdentifier("a texture shader instruction");
            if (stage >= maxStages_)
                lex_.fail(name, fmt::format("more than {} texture shader instructions (one per "
                                            "texture unit)",
                                            maxStages_));
            TextureShaderStage& st = setup_.stages[size_t(stage)];
            const Family* fam = nullptr;
            int part = 0;
            if (!parseFamilyName(name.text, fam, part)) {
                if (open)
                    lex_.fail(name, fmt::format("expected {}_{}of{} to continue the {} started "
                                                "at line {}",
                                                open->name, nextPart + 1, open->parts, open->name,
                                                openTok.line));
                parseSimple(name, st, stage);
            } else {
                if (open && (fam != open || part != nextPart))
                    lex_.fail(name, fmt::format("expected {}_{}of{} to continue the {} started "
                                                "at line {}",
                                                open->name, nextPart + 1, open->parts, open->name,
                                                openTok.line));
                if (!open && part != 0)
                    lex_.fail(name, fmt::format("{} without the {}_1of{} before it", name.text,
                                                fam->name, fam->parts));
                st.op = fam->op[part];
                lex_.expect('(', "'('");
                parseMapped(st, stage);
                if (fam->constEye && part == 0) {
                    for (int c = 0; c < 3; ++c) {
                        lex_.expect(',', "',' and the eye vector ex, ey, ez");
                        setup_.constEye[size_t(c)] = number();
                    }
                }
                lex_.expect(')', "')'");
                if (part == 0) openTok = name;
                open = part + 1 < fam->parts ? fam : nullptr;
                nextPart = part + 1;
            }
            lex_.expect(';', "';' after the instruction");
            ++stage;
        }
        if (open)
            lex_.failAtEnd(openTok, fmt::format("{} ends before {}_{}of{}", open->name, open->name,
                                                nextPart + 1, open->parts));
        if (stage == 0) lex_.failAtEnd(lex_.peek(), "no texture shader instructions");
        return setup_;
    }

  private:
    static bool parseFamilyName(std::string_view n, const Family*& fam, int& part) {
        for (const Family& f : kFamilies) {
            const std::string_view base = f.name;
            if (n.size() != base.size() + 5 || n.substr(0, base.size()) != base) continue;
            const std::string_view suf = n.substr(base.size());
            for (int p = 0; p < f.parts; ++p)
                if (suf == fmt::format("_{}of{}", p + 1, f.parts)) {
                    fam = &f;
                    part = p;
                    return true;
                }
        }
        return false;
    }

    void parseSimple(const Token& name, TextureShaderStage& st, int stage) {
        for (const Simple& s : kNoArgs)
            if (name.text == s.name) {
                st.op = s.op;
                lex_.expect('(', "'('");
                lex_.expect(')', fmt::format("')': {}() takes no arguments", s.name));
                return;
            }
        if (name.text == "cull_fragment") {
            st.op = TsOp::CullFragment;
            lex_.expect('(', "'('");
            for (int c = 0; c < 4; ++c) {
                if (c) lex_.expect(',', "',' (cull_fragment takes four modes for s, t, r, q)");
                const Token m = lex_.expectIdentifier("GEQUAL_TO_ZERO or LESS_THAN_ZERO");
                if (m.text == "GEQUAL_TO_ZERO") {
                    st.cull[size_t(c)] = TsCull::GEqual;
                } else if (m.text == "LESS_THAN_ZERO") {
                    st.cull[size_t(c)] = TsCull::Less;
                } else {
                    lex_.fail(m, "expected GEQUAL_TO_ZERO or LESS_THAN_ZERO");
                }
            }
            lex_.expect(')', "')'");
            return;
        }
        if (name.text == "dependent_ar" || name.text == "dependent_gb") {
            st.op = name.text == "dependent_ar" ? TsOp::DependentArTexture2D
                                                : TsOp::DependentGbTexture2D;
            lex_.expect('(', "'('");
            st.previous = texVariable(stage);
            lex_.expect(')', "')'");
            return;
        }
        for (const Offset& o : kOffsets)
            if (name.text == o.name) {
                st.op = o.op;
                lex_.expect('(', "'('");
                st.previous = texVariable(stage);
                for (int c = 0; c < 4; ++c) {
                    lex_.expect(',', "',' and the offset matrix a1, a2, a3, a4");
                    st.offsetMatrix[size_t(c)] = number();
                }
                if (o.scale) {
                    lex_.expect(',', "',' and the offset scale");
                    st.offsetScale = number();
                    lex_.expect(',', "',' and the offset bias");
                    st.offsetBias = number();
                }
                lex_.expect(')', "')'");
                return;
            }
        lex_.fail(name, "unknown texture shader instruction");
    }

    // texN or expand(texN).
    void parseMapped(TextureShaderStage& st, int stage) {
        if (lex_.peek().is("expand")) {
            lex_.next();
            lex_.expect('(', "'(' after expand");
            st.previous = texVariable(stage);
            lex_.expect(')', "')' closing expand(");
            st.mapping = TsDotMapping::ExpandNormal;
            return;
        }
        st.previous = texVariable(stage);
    }

    int texVariable(int stage) {
        const std::string units = fmt::format("a texture unit tex0..tex{}", maxStages_ - 1);
        const Token t = lex_.expectIdentifier(units);
        int n = -1;
        if (t.text.size() >= 4 && t.text.substr(0, 3) == "tex") {
            const auto* b = t.text.data() + 3;
            const auto* e = t.text.data() + t.text.size();
            const auto r = std::from_chars(b, e, n);
            if (r.ec != std::errc() || r.ptr != e) n = -1;
        }
        if (n < 0 || n >= maxStages_) lex_.fail(t, "expected " + units);
        if (n >= stage)
            lex_.fail(t, fmt::format("{} is not a previous stage of stage {} (the previous "
                                     "texture input must be a lower unit)",
                                     t.text, stage));
        return n;
    }

    float number() {
        bool neg = false;
        const Token first = lex_.peek();
        if (first.is('-') || first.is('+')) {
            neg = first.is('-');
            lex_.next();
        }
        const Token t = lex_.peek();
        if (t.kind != TokenKind::Number) lex_.fail(t, "expected a number");
        lex_.next();
        float v = 0.f;
        const auto r = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
        if (r.ec != std::errc()) lex_.fail(t, "number out of the binary32 range");
        return neg ? -v : v;
    }

    ProgramLexer lex_;
    int maxStages_;
    TextureShaderSetup setup_{};
};

}  // namespace

TextureShaderSetup parseTextureShaderText(std::string_view source, const std::string& file,
                                          int maxStages) {
    if (maxStages < 1 || maxStages > kMaxTextureUnits)
        throw InputError(
            fmt::format("texture shader stages {}: expected 1..{}", maxStages, kMaxTextureUnits));
    std::string text(source);
    const size_t unterminated = blankCComments(text);
    constexpr std::string_view kHeader = "!!TS1.0";
    if (text.compare(0, kHeader.size(), kHeader) != 0) {
        ProgramLexer lex(text, file, 0);
        lex.fail(lex.peek(), "a texture shader script starts with !!TS1.0");
    }
    if (unterminated != std::string::npos) failUnterminatedComment(text, unterminated, file);
    return TsParser(text, file, kHeader.size(), maxStages).parse();
}

}  // namespace tetrast::pipeline
