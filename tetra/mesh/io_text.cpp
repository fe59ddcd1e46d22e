// Shared reader machinery (tetra/mesh/io_detail.h): whole-file buffers, the located text
// cursor, the checks and field assembly several readers share, and the conforming split of
// hexahedra, wedges and pyramids into tets.
#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/file_output.h"
#include "core/limits.h"
#include "tetra/mesh/io_detail.h"

namespace tetrast::tetra::detail {

std::string readFileBytes(const std::filesystem::path& file) {
    requireInputFile(file, "a mesh file");
    std::FILE* f = std::fopen(file.c_str(), "rb");
    if (!f)
        throw InputError(FileLoc(file.string()),
                         std::string("cannot open file: ") + std::strerror(errno));
    std::string out;
    char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) throw InputError(FileLoc(file.string()), "read error");
    return out;
}

void writeFileBytes(const std::filesystem::path& file, std::string_view bytes) {
    writeFileAtomically(file, bytes);  // checked, and never a half-written file
}

bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(a[i])) !=
            std::tolower(static_cast<unsigned char>(b[i])))
            return false;
    return true;
}

std::string encodeName(const std::string& n) {
    std::string s;
    for (char c : n) {
        if (c == ' ' || c == '%' || c == '\t' || c == '\n' || c == '\r')
            s += fmt::format("%{:02X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        else
            s += c;
    }
    return s.empty() ? "unnamed" : s;
}

std::string decodeName(std::string_view t) {
    auto hex = [](char c) {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    std::string n;
    for (size_t i = 0; i < t.size(); ++i) {
        if (t[i] == '%' && i + 2 < t.size() && hex(t[i + 1]) >= 0 && hex(t[i + 2]) >= 0) {
            n += static_cast<char>(hex(t[i + 1]) * 16 + hex(t[i + 2]));
            i += 2;
        } else {
            n += t[i];
        }
    }
    return n;
}

std::string quote(std::string_view tok) {
    std::string s;
    for (char c : tok.substr(0, 40)) s += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    return "'" + s + (tok.size() > 40 ? "...'" : "'");
}

bool parseReal(std::string_view tok, double& out) {
    if (tok.empty()) return false;
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (*b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, out);
    if (ec == std::errc::result_out_of_range && p == e) {
        // Underflow gives a denormal or zero, overflow gives inf (caught as non-finite).
        out = std::strtod(std::string(tok).c_str(), nullptr);
        return true;
    }
    return ec == std::errc() && p == e;
}

bool parseInteger(std::string_view tok, int64_t& out) {
    if (tok.empty()) return false;
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (*b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, out);
    return ec == std::errc() && p == e;
}

template <bool kCrossLines>
bool TextCursor::skipBlanks() {
    while (pos_ < s_.size()) {
        const char c = s_[pos_];
        if (c == '\n') {
            if (!kCrossLines) return false;
            ++line_;
            ++pos_;
        } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
            ++pos_;
        } else if (comment_ && c == comment_) {
            while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
        } else {
            return true;
        }
    }
    return false;
}

bool TextCursor::skipSpace() { return skipBlanks<true>(); }

bool TextCursor::lineHasMore() { return skipBlanks<false>(); }

void TextCursor::skipLine() {
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    if (pos_ < s_.size()) {
        ++pos_;
        ++line_;
    }
}

std::string_view TextCursor::restOfLine() {
    const size_t b = pos_;
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    std::string_view r = s_.substr(b, pos_ - b);
    if (!r.empty() && r.back() == '\r') r.remove_suffix(1);
    if (pos_ < s_.size()) {
        ++pos_;
        ++line_;
    }
    return r;
}

std::string_view TextCursor::token(std::string_view what) {
    if (!skipSpace()) failAt(line_, "unexpected end of file, expected " + std::string(what));
    tokLine_ = line_;
    const size_t b = pos_;
    while (pos_ < s_.size()) {
        const char c = s_[pos_];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v' ||
            (comment_ && c == comment_))
            break;
        ++pos_;
    }
    return s_.substr(b, pos_ - b);
}

std::string_view TextCursor::peek() {
    const size_t p = pos_;
    const int64_t l = line_, tl = tokLine_;
    if (!skipSpace()) return {};
    std::string_view t = token("");
    pos_ = p;
    line_ = l;
    tokLine_ = tl;
    return t;
}

double TextCursor::real(std::string_view what) {
    const std::string_view t = token(what);
    double v;
    if (!parseReal(t, v)) fail("expected " + std::string(what) + " (a number), found " + quote(t));
    return v;
}

double TextCursor::finiteReal(std::string_view what) {
    const std::string_view t = token(what);
    double v;
    if (!parseReal(t, v)) fail("expected " + std::string(what) + " (a number), found " + quote(t));
    if (!std::isfinite(v))
        fail(std::string(what) + " is " + quote(t) + ", expected a finite number");
    return v;
}

int64_t TextCursor::integer(std::string_view what) {
    const std::string_view t = token(what);
    int64_t v;
    if (!parseInteger(t, v))
        fail("expected " + std::string(what) + " (an integer), found " + quote(t));
    return v;
}

void TextCursor::startBinary() {
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    if (pos_ < s_.size()) {
        ++pos_;
        ++line_;
    }
}

void TextCursor::expectItem(size_t i, size_t n, std::string_view what, int64_t declLine) {
    if (!skipSpace())
        failAt(line_, fmt::format("unexpected end of file: {} of the {} {} declared at line {} "
                                  "were found",
                                  i, n, what, declLine));
}

const char* TextCursor::binary(size_t n, std::string_view what) {
    if (n > s_.size() - pos_)
        failOffset(pos_, fmt::format("expected {} bytes of {} at offset {}, file has {}", n, what,
                                     pos_, s_.size()));
    const char* p = s_.data() + pos_;
    // Keep line numbers meaningful for the text that follows the payload.
    line_ += std::count(p, p + n, '\n');
    pos_ += n;
    return p;
}

void TextCursor::failAt(int64_t line, const std::string& msg) const {
    throw InputError(FileLoc::at(file_, line), msg);
}

void TextCursor::failOffset(size_t offset, const std::string& msg) const {
    throw InputError(FileLoc::elem(file_, "offset", static_cast<int64_t>(offset)), msg);
}

namespace {

// Faces of the linear VTK volume cells (local vertex numbers; -1 ends a triangle).
struct CellFaces {
    int vertices;
    int faceCount;
    std::array<std::array<int, 4>, 6> face;
};
constexpr CellFaces kHexFaces = {
    8, 6, {{{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}}};
constexpr CellFaces kWedgeFaces = {
    6, 5, {{{0, 1, 2, -1}, {3, 4, 5, -1}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}, {}}}};
constexpr CellFaces kPyramidFaces = {
    5, 5, {{{0, 1, 2, 3}, {0, 1, 4, -1}, {1, 2, 4, -1}, {2, 3, 4, -1}, {3, 0, 4, -1}, {}}}};

void pushOriented(TetMesh& mesh, Tet t) {
    mesh.tets.push_back(t);
    if (mesh.signedVolume(mesh.tets.size() - 1) < 0.0)
        std::swap(mesh.tets.back()[2], mesh.tets.back()[3]);
}

}  // namespace

void appendSplitCell(TetMesh& mesh, int vtkType, const uint32_t* ids) {
    const CellFaces* cf = nullptr;
    switch (vtkType) {
        case 12:
            cf = &kHexFaces;
            break;
        case 13:
            cf = &kWedgeFaces;
            break;
        case 14:
            cf = &kPyramidFaces;
            break;
        default:
            TETRAST_UNREACHABLE();
    }
    int apex = 0;
    for (int i = 1; i < cf->vertices; ++i)
        if (ids[i] < ids[apex]) apex = i;
    const uint32_t a = ids[apex];
    for (int f = 0; f < cf->faceCount; ++f) {
        const auto& fv = cf->face[static_cast<size_t>(f)];
        const int n = fv[3] < 0 ? 3 : 4;
        if (std::find(fv.begin(), fv.begin() + n, apex) != fv.begin() + n) continue;
        const uint32_t q[4] = {ids[fv[0]], ids[fv[1]], ids[fv[2]], n == 4 ? ids[fv[3]] : 0};
        if (n == 3) {
            pushOriented(mesh, {a, q[0], q[1], q[2]});
            continue;
        }
        int m = 0;
        for (int i = 1; i < 4; ++i)
            if (q[i] < q[m]) m = i;
        if (m % 2 == 0) {  // diagonal q0–q2
            pushOriented(mesh, {a, q[0], q[1], q[2]});
            pushOriented(mesh, {a, q[0], q[2], q[3]});
        } else {  // diagonal q1–q3
            pushOriented(mesh, {a, q[1], q[2], q[3]});
            pushOriented(mesh, {a, q[1], q[3], q[0]});
        }
    }
}

void checkSplit(int split, const std::string& file) {
    if (split != 5 && split != 6)
        throw InputError(FileLoc(file),
                         fmt::format("split must be 5 or 6 tets per hexahedron, got {}", split));
}

void appendComponentFields(TetMesh& mesh, const std::string& name, size_t ncomp, size_t npoints,
                           std::span<const double> values) {
    for (size_t k = 0; k < ncomp; ++k) {
        std::vector<double> f(npoints);
        for (size_t i = 0; i < npoints; ++i) f[i] = values[i * ncomp + k];
        mesh.fields.push_back({ncomp == 1 ? name : fmt::format("{}_{}", name, k), std::move(f)});
    }
}

void readIdNodes(TextCursor& c, int64_t n, int64_t declLine, TetMesh& mesh,
                 std::unordered_map<int64_t, uint32_t>& index) {
    c.requireRoom(static_cast<size_t>(n), 8, "nodes");
    index.reserve(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
        c.expectItem(static_cast<size_t>(i), static_cast<size_t>(n), "nodes", declLine);
        const int64_t id = c.integer("node id");
        if (!index.try_emplace(id, static_cast<uint32_t>(i)).second)
            c.fail(fmt::format("node id {} appears twice", id));
        const double x = c.finiteReal("x coordinate"), y = c.finiteReal("y coordinate"),
                     z = c.finiteReal("z coordinate");
        mesh.addVertex({x, y, z});
    }
}

}  // namespace tetrast::tetra::detail
