// Shared ARB program grammar (see arb_program_parser.h).
#include "pipeline/front/arb_program_parser.h"

#include <fmt/format.h>

#include <charconv>
#include <tuple>

namespace tetrast::pipeline::arb {

std::optional<int64_t> parseInt(std::string_view s) {
    int64_t v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
    return v;
}

std::optional<double> parseFloat(std::string_view s) {
    double v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
    return v;
}

namespace {
// xyzw → itself; rgba → xyzw when allowed; anything else unchanged (rejected by the caller).
// `set` records which name set a swizzle uses (1 xyzw, 2 rgba) so they are not mixed.
char componentName(char c, bool rgba, int& set) {
    const int mine = (c == 'x' || c == 'y' || c == 'z' || c == 'w') ? 1 : 2;
    if (mine == 2 && !rgba) return '?';
    static constexpr std::string_view kRgba = "rgba", kXyzw = "xyzw";
    const size_t k = kRgba.find(c);
    if (mine == 2 && k == std::string_view::npos) return '?';
    if (set != 0 && set != mine) return '?';
    set = mine;
    return mine == 1 ? c : kXyzw[k];
}
}  // namespace

std::optional<std::array<uint8_t, 4>> parseSwizzle(std::string_view s, bool rgba) {
    if (s.size() != 1 && s.size() != 4) return std::nullopt;
    std::array<uint8_t, 4> sel{};
    int set = 0;
    for (size_t i = 0; i < 4; ++i) {
        const char c = componentName(s[s.size() == 1 ? 0 : i], rgba, set);
        switch (c) {
            case 'x':
                sel[i] = kSelX;
                break;
            case 'y':
                sel[i] = kSelY;
                break;
            case 'z':
                sel[i] = kSelZ;
                break;
            case 'w':
                sel[i] = kSelW;
                break;
            default:
                return std::nullopt;
        }
    }
    return sel;
}

std::optional<uint8_t> parseMask(std::string_view s, bool rgba) {
    static constexpr std::string_view kComp = "xyzw";
    uint8_t mask = 0;
    int last = -1;
    int set = 0;
    for (char c : s) {
        const size_t k = kComp.find(componentName(c, rgba, set));
        if (k == std::string_view::npos || static_cast<int>(k) <= last) return std::nullopt;
        last = static_cast<int>(k);
        mask = static_cast<uint8_t>(mask | (1u << k));
    }
    if (mask == 0) return std::nullopt;
    return mask;
}

int sourceCount(Form f) {
    switch (f) {
        case Form::Arl:
        case Form::Vector1:
        case Form::Scalar1:
        case Form::Swz:
        case Form::Tex:
        case Form::Kil:
            return 1;
        case Form::Binary:
        case Form::BinaryScalar:
            return 2;
        case Form::Trinary:
            return 3;
    }
    return 0;
}

void parseOptionalWriteMask(ProgramLexer& lex, uint8_t& mask, bool rgba) {
    if (!lex.accept('.')) return;
    const Token m = lex.expectIdentifier("a write mask");
    const auto parsed = parseMask(m.text, rgba);
    if (!parsed) lex.fail(m, "bad write mask (a non-empty subset of xyzw, in that order)");
    mask = *parsed;
}

Parser::Parser(std::string_view src, const std::string& file, size_t start, Dialect dialect)
    : lex_(src, file, start), dialect_(dialect) {}

Token Parser::statements() {
    return readStatements(
        lex_, "OPTION must come before every other statement", [this] { option(); },
        [this](const Token& first) {
            if (!declaration()) instruction(first);
        });
}

bool Parser::declaration() {
    const Token& t = lex_.peek();
    if (t.is("ATTRIB")) {
        attribDecl();
    } else if (t.is("PARAM")) {
        paramDecl();
    } else if (t.is("TEMP")) {
        tempDecl(false);
    } else if (t.is("ADDRESS") && dialect_.allowAddress) {
        tempDecl(true);
    } else if (t.is("OUTPUT")) {
        outputDecl();
    } else if (t.is("ALIAS")) {
        aliasDecl();
    } else {
        return false;
    }
    return true;
}

Token Parser::newName() {
    const Token t = lex_.expectIdentifier("a name");
    for (const char* r : dialect_.reserved)
        if (t.text == r) lex_.fail(t, "reserved word used as a name");
    if (symbols_.count(std::string(t.text)) != 0) lex_.fail(t, "name already declared");
    return t;
}

int Parser::expectIndex(int limit, const char* what) {
    const Token n = lex_.next();
    const auto v = parseInt(n.text);
    if (n.kind != TokenKind::Number || !v) lex_.fail(n, fmt::format("expected {} index", what));
    if (*v < 0 || *v >= limit)
        lex_.fail(n, fmt::format("{} index out of range (0..{})", what, limit - 1));
    return static_cast<int>(*v);
}

int Parser::optionalBracketIndex(int limit, const char* what, int def) {
    if (!lex_.accept('[')) return def;
    const int v = expectIndex(limit, what);
    lex_.expect(']', "']'");
    return v;
}

void Parser::attribDecl() {
    lex_.next();
    const Token name = newName();
    lex_.expect('=', "'='");
    const std::string want = fmt::format("{}.<binding>", dialect_.attribKeyword);
    const Token v = lex_.expectIdentifier(want);
    if (v.text != dialect_.attribKeyword) lex_.fail(v, "expected " + want);
    symbols_[std::string(name.text)] = {SymKind::Attrib, attribBinding(v)};
    lex_.expect(';', "';'");
}

void Parser::tempDecl(bool address) {
    lex_.next();
    do {
        const Token name = newName();
        int& count = address ? addresses_ : temps_;
        const int limit = address ? 1 : dialect_.maxTemps;
        if (count == limit)
            lex_.fail(name, fmt::format("too many {} (limit {})",
                                        address ? "address registers" : "temporaries", limit));
        symbols_[std::string(name.text)] = {address ? SymKind::Address : SymKind::Temp, count++};
    } while (lex_.accept(','));
    lex_.expect(';', "';'");
}

void Parser::outputDecl() {
    lex_.next();
    const Token name = newName();
    lex_.expect('=', "'='");
    const Token r = lex_.expectIdentifier("result.<binding>");
    if (r.text != "result") lex_.fail(r, "expected result.<binding>");
    symbols_[std::string(name.text)] = {SymKind::Output, outputBinding()};
    lex_.expect(';', "';'");
}

void Parser::aliasDecl() {
    lex_.next();
    const Token name = newName();
    lex_.expect('=', "'='");
    const Token target = lex_.expectIdentifier("a declared name");
    const auto it = symbols_.find(std::string(target.text));
    if (it == symbols_.end()) lex_.fail(target, "ALIAS of an undeclared name");
    symbols_[std::string(name.text)] = it->second;
    lex_.expect(';', "';'");
}

double Parser::signedNumber() {
    bool neg = false;
    if (lex_.accept('-')) {
        neg = true;
    } else {
        lex_.accept('+');
    }
    const Token n = lex_.next();
    const auto v = parseFloat(n.text);
    if (n.kind != TokenKind::Number || !v) lex_.fail(n, "expected a number");
    return neg ? -*v : *v;
}

VpParamBinding Parser::constantVector() {  // after '{'
    VpParamBinding b;
    b.value = {0.0, 0.0, 0.0, 1.0};
    int n = 0;
    do {
        if (n == 4) lex_.fail(lex_.peek(), "a constant vector has at most four components");
        b.value[static_cast<size_t>(n++)] = signedNumber();
    } while (lex_.accept(','));
    lex_.expect('}', "'}'");
    return b;
}

std::vector<VpParamBinding> Parser::programBinding(bool multi) {
    lex_.expect('.', "'.' after program");
    const Token k = lex_.expectIdentifier("env or local");
    VpParamBinding b;
    int limit = 0;
    if (k.text == "env") {
        b.kind = VpParamBinding::Kind::Env;
        limit = dialect_.envParams;
    } else if (k.text == "local") {
        b.kind = VpParamBinding::Kind::Local;
        limit = dialect_.localParams;
    } else {
        lex_.fail(k, "expected env or local");
    }
    lex_.expect('[', "'['");
    const int first = expectIndex(limit, "program parameter");
    int last = first;
    if (lex_.peek().is('.')) {
        const Token dot = lex_.next();
        if (!multi) lex_.fail(dot, "a range is only allowed in an array initializer");
        lex_.expect('.', "'..'");
        const Token lt = lex_.peek();
        last = expectIndex(limit, "program parameter");
        if (last < first) lex_.fail(lt, "range end before its start");
    }
    lex_.expect(']', "']'");
    std::vector<VpParamBinding> out;
    for (int i = first; i <= last; ++i) {
        b.index = static_cast<uint16_t>(i);
        out.push_back(b);
    }
    return out;
}

// state.<...>; a matrix without .row[] gives four rows (only if `multi`).
std::vector<VpParamBinding> Parser::stateBinding(bool multi) {
    lex_.expect('.', "'.' after state");
    const Token cat = lex_.expectIdentifier("a state category");
    auto word = [&](std::initializer_list<std::string_view> allowed) {
        const Token w = lex_.expectIdentifier("a state property");
        for (auto a : allowed)
            if (w.text == a) return std::string(w.text);
        lex_.fail(w, "unknown state property");
    };
    auto dotWord = [&](std::initializer_list<std::string_view> allowed) {
        lex_.expect('.', "'.'");
        return word(allowed);
    };
    const bool fp = dialect_.fragment;
    VpParamBinding b;
    b.kind = VpParamBinding::Kind::StateVector;
    std::string key = "state.";
    if (cat.text == "material") {
        lex_.expect('.', "'.'");
        std::string face = "front";
        std::string prop =
            word({"front", "back", "ambient", "diffuse", "specular", "emission", "shininess"});
        if (prop == "front" || prop == "back") {
            face = prop;
            prop = dotWord({"ambient", "diffuse", "specular", "emission", "shininess"});
        }
        key += "material." + face + "." + prop;
    } else if (cat.text == "light") {
        lex_.expect('[', "'['");
        const int n = expectIndex(8, "light");
        lex_.expect(']', "']'");
        std::string prop =
            dotWord({"ambient", "diffuse", "specular", "position", "attenuation", "spot", "half"});
        if (prop == "spot") prop += "." + dotWord({"direction"});
        key += fmt::format("light[{}].{}", n, prop);
    } else if (cat.text == "lightmodel") {
        std::string prop = dotWord({"ambient", "scenecolor", "front", "back"});
        if (prop == "scenecolor") prop = "front.scenecolor";
        if (prop == "front" || prop == "back") prop += "." + dotWord({"scenecolor"});
        key += "lightmodel." + prop;
    } else if (cat.text == "lightprod") {
        lex_.expect('[', "'['");
        const int n = expectIndex(8, "light");
        lex_.expect(']', "']'");
        std::string face = "front";
        std::string prop = dotWord({"front", "back", "ambient", "diffuse", "specular"});
        if (prop == "front" || prop == "back") {
            face = prop;
            prop = dotWord({"ambient", "diffuse", "specular"});
        }
        key += fmt::format("lightprod[{}].{}.{}", n, face, prop);
    } else if (cat.text == "fog") {
        key += "fog." + dotWord({"color", "params"});
    } else if (cat.text == "matrix") {
        return matrixBinding(multi);
    } else if (!fp && cat.text == "texgen") {
        const int n = optionalBracketIndex(kVpTextureUnits, "texture unit", 0);
        const std::string plane = dotWord({"eye", "object"});
        key += fmt::format("texgen[{}].{}.{}", n, plane, dotWord({"s", "t", "r", "q"}));
    } else if (!fp && cat.text == "clip") {
        lex_.expect('[', "'['");
        const int n = expectIndex(6, "clip plane");
        lex_.expect(']', "']'");
        key += fmt::format("clip[{}].{}", n, dotWord({"plane"}));
    } else if (!fp && cat.text == "point") {
        key += "point." + dotWord({"size", "attenuation"});
    } else if (fp && cat.text == "texenv") {
        const int n = optionalBracketIndex(kVpTextureUnits, "texture unit", 0);
        key += fmt::format("texenv[{}].{}", n, dotWord({"color"}));
    } else if (fp && cat.text == "depth") {
        key += "depth." + dotWord({"range"});
    } else {
        lex_.fail(cat, "unknown state category");
    }
    b.stateKey = key;
    return {b};
}

std::vector<VpParamBinding> Parser::matrixBinding(bool multi) {
    lex_.expect('.', "'.' after matrix");
    const Token m = lex_.expectIdentifier("a matrix name");
    VpParamBinding b;
    b.kind = VpParamBinding::Kind::MatrixRow;
    if (m.text == "modelview") {
        b.matrix = VpMatrix::Modelview;
        if (optionalBracketIndex(32, "modelview matrix", 0) != 0)
            TETRAST_UNSUPPORTED("state.matrix.modelview[n>0] (ARB_vertex_blend)");
    } else if (m.text == "projection") {
        b.matrix = VpMatrix::Projection;
    } else if (m.text == "mvp") {
        b.matrix = VpMatrix::Mvp;
    } else if (m.text == "texture") {
        b.matrix = VpMatrix::Texture;
        b.index = static_cast<uint16_t>(optionalBracketIndex(kVpTextureUnits, "texture unit", 0));
    } else if (m.text == "palette") {
        TETRAST_UNSUPPORTED("state.matrix.palette (ARB_matrix_palette)");
    } else if (m.text == "program") {
        b.matrix = VpMatrix::Program;
        lex_.expect('[', "'['");
        b.index = static_cast<uint16_t>(expectIndex(kVpProgramMatrices, "program matrix"));
        lex_.expect(']', "']'");
    } else {
        lex_.fail(m, "unknown matrix");
    }
    int first = 0, last = 3;
    bool rowGiven = false;
    while (lex_.peek().is('.')) {
        lex_.next();
        const Token w = lex_.expectIdentifier("inverse, transpose, invtrans or row");
        if (w.text == "row") {
            lex_.expect('[', "'['");
            first = last = expectIndex(4, "matrix row");
            if (lex_.peek().is('.')) {
                const Token dot = lex_.next();
                if (!multi) lex_.fail(dot, "a row range is only allowed in an array");
                lex_.expect('.', "'..'");
                const Token lt = lex_.peek();
                last = expectIndex(4, "matrix row");
                if (last < first) lex_.fail(lt, "range end before its start");
            }
            lex_.expect(']', "']'");
            rowGiven = true;
            break;
        }
        if (b.transform != VpMatrixTransform::Identity)
            lex_.fail(w, "only one matrix modifier is allowed");
        if (w.text == "inverse") {
            b.transform = VpMatrixTransform::Inverse;
        } else if (w.text == "transpose") {
            b.transform = VpMatrixTransform::Transpose;
        } else if (w.text == "invtrans") {
            b.transform = VpMatrixTransform::InverseTranspose;
        } else {
            lex_.fail(w, "expected inverse, transpose, invtrans or row");
        }
    }
    if (!rowGiven && !multi)
        lex_.fail(lex_.peek(), "a single parameter needs one matrix row (.row[n])");
    std::vector<VpParamBinding> out;
    for (int r = first; r <= last; ++r) {
        b.row = static_cast<uint8_t>(r);
        out.push_back(b);
    }
    return out;
}

std::vector<VpParamBinding> Parser::paramItem(bool multi, bool declaration) {
    const Token t = lex_.peek();
    if (t.is("state")) {
        lex_.next();
        return stateBinding(multi);
    }
    if (t.is("program")) {
        lex_.next();
        return programBinding(multi);
    }
    if (t.is('{')) {
        lex_.next();
        return {constantVector()};
    }
    if (t.kind == TokenKind::Number || (declaration && (t.is('-') || t.is('+')))) {
        VpParamBinding b;
        const double v = signedNumber();
        b.value = {v, v, v, v};
        return {b};
    }
    lex_.fail(t, "expected a parameter binding (state.*, program.*, or a constant)");
}

int Parser::newParamObject(std::vector<VpParamBinding> items, bool isArray) {
    ParamObject o;
    o.items = std::move(items);
    o.isArray = isArray;
    objects_.push_back(std::move(o));
    return static_cast<int>(objects_.size()) - 1;
}

void Parser::paramDecl() {
    lex_.next();
    const Token name = newName();
    const int maxSlots = dialect_.maxParamSlots;
    if (lex_.accept('[')) {
        std::optional<int64_t> size;
        Token sizeTok = lex_.peek();
        if (!lex_.peek().is(']')) {
            const Token n = lex_.next();
            size = parseInt(n.text);
            if (n.kind != TokenKind::Number || !size || *size <= 0 || *size > maxSlots)
                lex_.fail(n, fmt::format("array size must be 1..{}", maxSlots));
        }
        lex_.expect(']', "']'");
        lex_.expect('=', "'='");
        lex_.expect('{', "'{' to start the array initializer");
        std::vector<VpParamBinding> items;
        do {
            auto part = paramItem(true, true);
            items.insert(items.end(), part.begin(), part.end());
        } while (lex_.accept(','));
        const Token close = lex_.expect('}', "'}'");
        if (size && static_cast<int64_t>(items.size()) != *size)
            lex_.fail(sizeTok,
                      fmt::format("array size {} but {} initializers", *size, items.size()));
        if (items.size() > static_cast<size_t>(maxSlots))
            lex_.fail(close, fmt::format("array larger than {} parameters", maxSlots));
        symbols_[std::string(name.text)] = {SymKind::Param, newParamObject(std::move(items), true)};
    } else {
        lex_.expect('=', "'='");
        auto items = paramItem(false, true);
        symbols_[std::string(name.text)] = {SymKind::Param,
                                            newParamObject(std::move(items), false)};
    }
    lex_.expect(';', "';'");
}

size_t Parser::swizzleSuffix(VpSrc& s, Token& swzTok) {
    swzTok = lex_.peek();
    if (!lex_.accept('.')) return 4;
    swzTok = lex_.expectIdentifier("a swizzle");
    const auto sel = parseSwizzle(swzTok.text, dialect_.rgba);
    if (!sel) lex_.fail(swzTok, "bad swizzle (one component or four, from xyzw)");
    std::copy(sel->begin(), sel->end(), s.swizzle);
    return swzTok.text.size();
}

VpSrc Parser::source(size_t instr, int srcIndex, bool scalar, bool allowSwizzle) {
    VpSrc s;
    bool scalarLiteral = false;
    if (lex_.accept('-')) {
        s.negate = 0xF;
    } else {
        lex_.accept('+');
    }
    const Token t = lex_.peek();
    auto pendingParam = [&](int object, int element) {
        s.file = VpFile::Param;
        pending_.push_back({instr, srcIndex, object, element});
    };
    if (t.is(dialect_.attribKeyword)) {
        lex_.next();
        s.file = VpFile::Attrib;
        s.index = static_cast<uint16_t>(attribBinding(t));
    } else if (t.is("state") || t.is("program") || t.is('{') || t.kind == TokenKind::Number) {
        // A scalar literal is (c, c, c, c): usable as a scalar operand without a suffix.
        scalarLiteral = t.kind == TokenKind::Number;
        auto items = paramItem(false, false);
        pendingParam(newParamObject(std::move(items), false), 0);
    } else if (t.kind == TokenKind::Identifier) {
        lex_.next();
        const auto it = symbols_.find(std::string(t.text));
        if (it == symbols_.end()) lex_.fail(t, "undeclared name");
        const Symbol sym = it->second;
        switch (sym.kind) {
            case SymKind::Temp:
                s.file = VpFile::Temp;
                s.index = static_cast<uint16_t>(sym.index);
                break;
            case SymKind::Attrib:
                s.file = VpFile::Attrib;
                s.index = static_cast<uint16_t>(sym.index);
                break;
            case SymKind::Output:
                lex_.fail(t, "outputs are write-only");
            case SymKind::Address:
                lex_.fail(t, "address registers can only be used for relative addressing");
            case SymKind::Param:
                paramUse(s, sym.index, t, instr, srcIndex);
                break;
        }
    } else {
        lex_.fail(t, "expected a source operand");
    }
    if (!allowSwizzle) {
        if (lex_.peek().is('.'))
            lex_.fail(lex_.peek(), "SWZ takes its components as separate operands");
        return s;
    }
    Token swzTok;
    const size_t n = swizzleSuffix(s, swzTok);
    if (scalar && n != 1 && !(scalarLiteral && swzTok.kind != TokenKind::Identifier))
        lex_.fail(swzTok, "a scalar operand needs exactly one component (e.g. .x)");
    return s;
}

void Parser::paramUse(VpSrc& s, int object, const Token& nameTok, size_t instr, int srcIndex) {
    ParamObject& o = objects_[static_cast<size_t>(object)];
    s.file = VpFile::Param;
    if (!o.isArray) {
        if (lex_.peek().is('['))
            lex_.fail(lex_.peek(), "indexing a parameter that is not an array");
        pending_.push_back({instr, srcIndex, object, 0});
        return;
    }
    if (!lex_.accept('['))
        lex_.fail(lex_.peek(), fmt::format("array '{}' needs an index", nameTok.text));
    const Token t = lex_.peek();
    if (t.kind == TokenKind::Number) {
        const int i = expectIndex(static_cast<int>(o.items.size()), "array");
        pending_.push_back({instr, srcIndex, object, i});
    } else if (t.kind == TokenKind::Identifier && dialect_.allowAddress) {
        lex_.next();
        const auto it = symbols_.find(std::string(t.text));
        if (it == symbols_.end() || it->second.kind != SymKind::Address)
            lex_.fail(t, "expected an array index or an address register");
        lex_.expect('.', "'.x' after the address register");
        const Token x = lex_.expectIdentifier("x");
        if (x.text != "x") lex_.fail(x, "address registers have only the x component");
        int offset = 0;
        if (lex_.peek().is('+') || lex_.peek().is('-')) {
            const bool minus = lex_.next().is('-');
            const Token n = lex_.next();
            const auto v = parseInt(n.text);
            if (n.kind != TokenKind::Number || !v) lex_.fail(n, "expected an offset");
            if (minus ? *v > 64 : *v > 63) lex_.fail(n, "relative offset out of range (-64..+63)");
            offset = static_cast<int>(minus ? -*v : *v);
        }
        o.relative = true;
        s.file = VpFile::ParamRel;
        s.offset = static_cast<int16_t>(offset);
        s.arraySize = static_cast<uint16_t>(o.items.size());
        pending_.push_back({instr, srcIndex, object, -1});
    } else {
        lex_.fail(t, dialect_.allowAddress ? "expected an array index"
                                           : "expected a constant array index (fragment "
                                             "programs have no relative addressing)");
    }
    lex_.expect(']', "']'");
}

void Parser::extendedSwizzle(VpSrc& s) {
    int set = 0;
    for (int c = 0; c < 4; ++c) {
        lex_.expect(',', "',' and a SWZ component");
        bool neg = false;
        if (lex_.accept('-')) {
            neg = true;
        } else {
            lex_.accept('+');
        }
        const Token e = lex_.next();
        uint8_t sel = 0;
        const char name = e.kind == TokenKind::Identifier && e.text.size() == 1
                              ? componentName(e.text[0], dialect_.rgba, set)
                              : '?';
        if (e.kind == TokenKind::Number && e.text == "0") {
            sel = kSelZero;
        } else if (e.kind == TokenKind::Number && e.text == "1") {
            sel = kSelOne;
        } else if (name == 'x') {
            sel = kSelX;
        } else if (name == 'y') {
            sel = kSelY;
        } else if (name == 'z') {
            sel = kSelZ;
        } else if (name == 'w') {
            sel = kSelW;
        } else {
            lex_.fail(e, dialect_.rgba ? "a SWZ component is one of 0, 1, x, y, z, w (or r, g, "
                                         "b, a; not mixed)"
                                       : "a SWZ component is one of 0, 1, x, y, z, w");
        }
        s.swizzle[c] = sel;
        s.negate = static_cast<uint8_t>((s.negate & ~(1u << c)) |
                                        ((neg != ((s.negate >> c) & 1)) ? (1u << c) : 0u));
    }
}

VpDst Parser::destination(Token* where) {
    const Token t = lex_.expectIdentifier("a destination");
    if (where) *where = t;
    VpDst d;
    if (t.is("result")) {
        d.file = VpFile::Output;
        d.index = static_cast<uint16_t>(outputBinding());
    } else {
        const auto it = symbols_.find(std::string(t.text));
        if (it == symbols_.end()) lex_.fail(t, "undeclared name");
        switch (it->second.kind) {
            case SymKind::Temp:
                d.file = VpFile::Temp;
                d.index = static_cast<uint16_t>(it->second.index);
                break;
            case SymKind::Output:
                d.file = VpFile::Output;
                d.index = static_cast<uint16_t>(it->second.index);
                break;
            case SymKind::Address:
                lex_.fail(t, "only ARL writes address registers");
            default:
                lex_.fail(t, "destination must be a temporary or an output");
        }
    }
    parseOptionalWriteMask(lex_, d.mask, dialect_.rgba);
    return d;
}

std::vector<VpParamBinding> Parser::allocateParameters(
    const Token& endTok, const std::function<VpSrc&(size_t instr, int src)>& operand) {
    std::vector<VpParamBinding> slots;
    using Key =
        std::tuple<int, uint64_t, uint64_t, uint64_t, uint64_t, int, int, int, int, std::string>;
    std::map<Key, int> shared;
    auto keyOf = [](const VpParamBinding& b) {
        if (b.kind == VpParamBinding::Kind::Constant)
            return Key{0,
                       std::bit_cast<uint64_t>(b.value[0]),
                       std::bit_cast<uint64_t>(b.value[1]),
                       std::bit_cast<uint64_t>(b.value[2]),
                       std::bit_cast<uint64_t>(b.value[3]),
                       0,
                       0,
                       0,
                       0,
                       ""};
        return Key{static_cast<int>(b.kind) + 1,
                   0,
                   0,
                   0,
                   0,
                   b.index,
                   static_cast<int>(b.matrix),
                   static_cast<int>(b.transform),
                   b.row,
                   b.stateKey};
    };
    for (ParamObject& o : objects_) {
        if (!o.relative) continue;
        for (const auto& item : o.items) {
            o.slots.push_back(static_cast<int>(slots.size()));
            slots.push_back(item);
        }
    }
    for (ParamObject& o : objects_) {
        if (o.relative) continue;
        for (const auto& item : o.items) {
            const Key k = keyOf(item);
            auto it = shared.find(k);
            if (it == shared.end()) {
                it = shared.emplace(k, static_cast<int>(slots.size())).first;
                slots.push_back(item);
            }
            o.slots.push_back(it->second);
        }
    }
    if (slots.size() > static_cast<size_t>(dialect_.maxParamSlots))
        lex_.failAtEnd(endTok, fmt::format("too many program parameters: {} (limit {})",
                                           slots.size(), dialect_.maxParamSlots));
    for (const PendingParam& p : pending_) {
        const ParamObject& o = objects_[static_cast<size_t>(p.object)];
        VpSrc& s = operand(p.instr, p.src);
        s.index =
            static_cast<uint16_t>(o.slots[static_cast<size_t>(p.element < 0 ? 0 : p.element)]);
    }
    return slots;
}

}  // namespace tetrast::pipeline::arb
