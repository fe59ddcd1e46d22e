// Surface readers/writers for TetGen input: OFF, PLY (ascii / binary LE / binary BE), STL
// (ascii / binary). Formats: OFF — Geomview's Object File Format; PLY — Turk's Stanford
// polygon file format; STL — 3D Systems' stereolithography format (binary: 80-byte header,
// uint32 count, 50 bytes per facet).
#include "tetra/mesh/surface_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include "core/error.h"
#include "core/limits.h"
#include "tetra/mesh/io_detail.h"

namespace tetrast::tetra {

namespace fs = std::filesystem;

namespace {

std::string readAll(const fs::path& file) {
    requireInputFile(file, "a surface file");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(FileLoc(file.string()), "cannot open file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(FileLoc(file.string()), "read error");
    return ss.str();
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Whitespace-separated tokens with line numbers (detail::TextCursor), with the number
// parsing and messages of the surface formats: no NaN or Inf, no '+' on integers.
class Tokens {
  public:
    Tokens(std::string_view s, std::string file, char comment) : c_(s, std::move(file), comment) {}

    bool more() { return c_.skipSpace(); }
    std::string_view next(std::string_view what) { return c_.token(what); }
    double real(std::string_view what) {
        const std::string_view t = next(what);
        double v = 0.0;
        const char* b = t.data();
        if (!t.empty() && t[0] == '+') ++b;
        auto [p, ec] = std::from_chars(b, t.data() + t.size(), v);
        if (ec != std::errc() || p != t.data() + t.size()) {
            if (ec == std::errc::result_out_of_range)
                fail(fmt::format("{} '{}' is out of the double range", what, t));
            fail(fmt::format("expected {} (a number), got '{}'", what, t));
        }
        if (!std::isfinite(v)) fail(fmt::format("{} is {} (expected a finite number)", what, t));
        return v;
    }
    int64_t integer(std::string_view what) {
        const std::string_view t = next(what);
        int64_t v = 0;
        auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        if (ec != std::errc() || p != t.data() + t.size())
            fail(fmt::format("expected {} (an integer), got '{}'", what, t));
        return v;
    }
    void skipRestOfLine() { c_.skipLine(); }
    [[noreturn]] void fail(const std::string& msg) const { c_.fail(msg); }
    int64_t tokenLine() const { return c_.tokenLine(); }
    int64_t line() const { return c_.line(); }

  private:
    detail::TextCursor c_;
};

uint32_t checkIndex(Tokens& t, int64_t v, size_t n, const char* what) {
    if (v < 0 || static_cast<uint64_t>(v) >= n)
        t.fail(fmt::format("{} index {} out of range [0, {})", what, v, n));
    return static_cast<uint32_t>(v);
}

// --- PLY ---------------------------------------------------------------------------------

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool plyType(const std::string& n, PlyType& t) {
    static const std::map<std::string, PlyType> m = {
        {"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},
        {"uint8", PlyType::U8},   {"short", PlyType::I16},   {"int16", PlyType::I16},
        {"ushort", PlyType::U16}, {"uint16", PlyType::U16},  {"int", PlyType::I32},
        {"int32", PlyType::I32},  {"uint", PlyType::U32},    {"uint32", PlyType::U32},
        {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64},
        {"float64", PlyType::F64}};
    auto it = m.find(n);
    if (it == m.end()) return false;
    t = it->second;
    return true;
}

size_t plySize(PlyType t) {
    switch (t) {
        case PlyType::I8:
        case PlyType::U8:
            return 1;
        case PlyType::I16:
        case PlyType::U16:
            return 2;
        case PlyType::I32:
        case PlyType::U32:
        case PlyType::F32:
            return 4;
        case PlyType::F64:
            return 8;
    }
    return 0;
}

bool plyIsInteger(PlyType t) { return t != PlyType::F32 && t != PlyType::F64; }

struct PlyProperty {
    std::string name;
    bool list = false;
    PlyType countType = PlyType::U8;
    PlyType type = PlyType::F32;
};

struct PlyElement {
    std::string name;
    uint64_t count = 0;
    int64_t line = 0;
    std::vector<PlyProperty> props;
};

template <typename T>
T loadLE(const unsigned char* p, bool bigEndian) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (bigEndian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

double plyDecode(const unsigned char* p, PlyType t, bool be) {
    switch (t) {
        case PlyType::I8:
            return static_cast<double>(static_cast<int8_t>(p[0]));
        case PlyType::U8:
            return static_cast<double>(p[0]);
        case PlyType::I16:
            return static_cast<double>(loadLE<int16_t>(p, be));
        case PlyType::U16:
            return static_cast<double>(loadLE<uint16_t>(p, be));
        case PlyType::I32:
            return static_cast<double>(loadLE<int32_t>(p, be));
        case PlyType::U32:
            return static_cast<double>(loadLE<uint32_t>(p, be));
        case PlyType::F32:
            return static_cast<double>(loadLE<float>(p, be));
        case PlyType::F64:
            return loadLE<double>(p, be);
    }
    return 0.0;
}

}  // namespace

bool isSurfaceFile(const fs::path& file) {
    const std::string e = lower(file.extension().string());
    return e == ".off" || e == ".ply" || e == ".stl";
}

SurfaceMesh readSurface(const fs::path& file) {
    const std::string e = lower(file.extension().string());
    if (e == ".off") return readOff(file);
    if (e == ".ply") return readPly(file);
    if (e == ".stl") return readStl(file);
    throw InputError(FileLoc(file.string()),
                     fmt::format("unknown surface format '{}' (expected .off, .ply or .stl)", e));
}

SurfaceMesh readOff(const fs::path& file) {
    const std::string name = file.string();
    const std::string text = readAll(file);
    Tokens t(text, name, '#');
    const std::string_view magic = t.next("the OFF header");
    if (magic != "OFF") {
        if (magic.size() > 3 && magic.substr(magic.size() - 3) == "OFF")
            TETRAST_UNSUPPORTED_AT(FileLoc::at(name, t.tokenLine()),
                                   fmt::format("OFF variant '{}' (only plain OFF)", magic));
        t.fail(fmt::format("expected the header 'OFF', got '{}'", magic));
    }
    const int64_t nv = t.integer("the vertex count");
    const int64_t nf = t.integer("the face count");
    t.integer("the edge count");
    if (nv < 3 || nv > (int64_t{1} << 31)) t.fail(fmt::format("bad vertex count {}", nv));
    if (nf < 1 || nf > (int64_t{1} << 31)) t.fail(fmt::format("bad face count {}", nf));
    // Each vertex takes at least 6 bytes ("0 0 0\n"): a count the file cannot hold is an
    // error before anything is allocated (small counts are left to the loop, whose
    // end-of-file message names the line).
    const size_t need = 6 * static_cast<size_t>(nv);
    if (need > text.size() && need > (size_t{1} << 20))
        t.fail(
            fmt::format("{} vertices declared, but the file has only {} bytes (at least 6 per "
                        "vertex needed)",
                        nv, text.size()));
    SurfaceMesh s;
    s.points.reserve(static_cast<size_t>(nv));
    for (int64_t i = 0; i < nv; ++i) {
        const std::string what = fmt::format("vertex {} of {}", i, nv);
        const double x = t.real(what), y = t.real(what), z = t.real(what);
        s.points.push_back({x, y, z});
    }
    for (int64_t i = 0; i < nf; ++i) {
        const std::string what = fmt::format("face {} of {}", i, nf);
        const int64_t n = t.integer(what);
        if (n < 3 || n > 1 << 20)
            t.fail(fmt::format("face {} has {} vertices (need at least 3)", i, n));
        std::vector<uint32_t> f;
        for (int64_t k = 0; k < n; ++k)
            f.push_back(checkIndex(t, t.integer(what), s.points.size(), "vertex"));
        // Face colours after the indices (on the same line) are ignored.
        const int64_t ln = t.tokenLine();
        if (t.more() && t.line() == ln) t.skipRestOfLine();
        s.faces.push_back(std::move(f));
    }
    return s;
}

namespace {

enum class PlyFormat { Ascii, BinLE, BinBE };

struct PlyHeader {
    PlyFormat format = PlyFormat::Ascii;
    std::vector<PlyElement> elems;
    size_t bodyAt = 0;  // first byte after the end_header line
    int64_t lines = 0;  // lines of the header, end_header included
};

// The header: lines from "ply" up to "end_header" (format, element, property, comments).
PlyHeader readPlyHeader(const std::string& data, const std::string& name) {
    PlyHeader h;
    size_t& pos = h.bodyAt;
    int64_t& line = h.lines;
    auto nextLine = [&](std::string& out) {
        if (pos >= data.size()) return false;
        size_t e = data.find('\n', pos);
        if (e == std::string::npos) e = data.size();
        out = data.substr(pos, e - pos);
        if (!out.empty() && out.back() == '\r') out.pop_back();
        pos = std::min(e + 1, data.size());  // the last line may lack its line break
        ++line;
        return true;
    };
    auto failLine = [&](const std::string& msg) -> void {
        throw InputError(FileLoc::at(name, line), msg);
    };
    std::string l;
    if (!nextLine(l) || l != "ply") {
        line = 1;
        failLine("expected the magic line 'ply'");
    }
    bool haveFormat = false, ended = false;
    while (nextLine(l)) {
        std::istringstream ls(l);
        std::string kw;
        ls >> kw;
        if (kw.empty() || kw == "comment" || kw == "obj_info") continue;
        if (kw == "end_header") {
            ended = true;
            break;
        }
        if (kw == "format") {
            std::string f, ver;
            ls >> f >> ver;
            if (f == "ascii")
                h.format = PlyFormat::Ascii;
            else if (f == "binary_little_endian")
                h.format = PlyFormat::BinLE;
            else if (f == "binary_big_endian")
                h.format = PlyFormat::BinBE;
            else
                failLine(
                    fmt::format("unknown PLY format '{}' (expected ascii, "
                                "binary_little_endian or binary_big_endian)",
                                f));
            if (ver != "1.0") failLine(fmt::format("unsupported PLY version '{}'", ver));
            haveFormat = true;
        } else if (kw == "element") {
            PlyElement e;
            long long c = -1;
            ls >> e.name >> c;
            if (e.name.empty() || c < 0 || ls.fail())
                failLine("expected 'element NAME COUNT' with COUNT >= 0");
            e.count = static_cast<uint64_t>(c);
            e.line = line;
            h.elems.push_back(e);
        } else if (kw == "property") {
            if (h.elems.empty()) failLine("property before any element");
            PlyProperty p;
            std::string t1;
            ls >> t1;
            if (t1 == "list") {
                std::string ct, it;
                ls >> ct >> it >> p.name;
                p.list = true;
                if (!plyType(ct, p.countType) || !plyIsInteger(p.countType))
                    failLine(fmt::format("bad list count type '{}'", ct));
                if (!plyType(it, p.type)) failLine(fmt::format("unknown property type '{}'", it));
            } else {
                ls >> p.name;
                if (!plyType(t1, p.type)) failLine(fmt::format("unknown property type '{}'", t1));
            }
            if (p.name.empty()) failLine("property without a name");
            h.elems.back().props.push_back(p);
        } else {
            failLine(fmt::format("unknown header keyword '{}'", kw));
        }
    }
    if (!ended) failLine("header has no 'end_header' line");
    if (!haveFormat) failLine("header has no 'format' line");
    return h;
}

// The elements and properties a surface is built from: the vertex element with its x, y, z
// properties and the face element with its vertex index list.
struct PlyRoles {
    const PlyElement* vertexEl = nullptr;
    const PlyElement* faceEl = nullptr;
    int ix = -1, iy = -1, iz = -1, ifc = -1;
};

PlyRoles plyRoles(const std::vector<PlyElement>& elems, const std::string& name) {
    PlyRoles r;
    for (const auto& e : elems) {
        if (e.name == "vertex") r.vertexEl = &e;
        if (e.name == "face") r.faceEl = &e;
    }
    if (!r.vertexEl || !r.faceEl)
        throw InputError(FileLoc(name), "PLY needs a 'vertex' and a 'face' element");
    for (size_t k = 0; k < r.vertexEl->props.size(); ++k) {
        const auto& p = r.vertexEl->props[k];
        if (p.list) continue;
        if (p.name == "x") r.ix = static_cast<int>(k);
        if (p.name == "y") r.iy = static_cast<int>(k);
        if (p.name == "z") r.iz = static_cast<int>(k);
    }
    for (size_t k = 0; k < r.faceEl->props.size(); ++k) {
        const auto& p = r.faceEl->props[k];
        if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
            r.ifc = static_cast<int>(k);
            if (!plyIsInteger(p.type))
                throw InputError(FileLoc::at(name, r.faceEl->line),
                                 "face indices must be integers");
        }
    }
    if (r.ix < 0 || r.iy < 0 || r.iz < 0)
        throw InputError(FileLoc::at(name, r.vertexEl->line), "vertex element needs x, y and z");
    if (r.ifc < 0)
        throw InputError(FileLoc::at(name, r.faceEl->line),
                         "face element needs a list property vertex_indices");
    if (r.vertexEl->count > (1u << 31) || r.faceEl->count > (1u << 31))
        throw InputError(FileLoc(name), "too many vertices or faces");
    return r;
}

// Sets coordinate k of a vertex if property k is x, y or z.
void setPlyCoordinate(const PlyRoles& r, size_t k, double v, glm::dvec3& p) {
    if (static_cast<int>(k) == r.ix) p.x = v;
    if (static_cast<int>(k) == r.iy) p.y = v;
    if (static_cast<int>(k) == r.iz) p.z = v;
}

// The body of an ASCII PLY; messages add the header length to the body's line numbers.
SurfaceMesh readPlyAscii(const std::string& data, const PlyHeader& h, const PlyRoles& r,
                         const std::string& name) {
    SurfaceMesh s;
    const size_t nv = static_cast<size_t>(r.vertexEl->count);
    Tokens b(std::string_view(data).substr(h.bodyAt), name, 0);
    try {
        for (const auto& e : h.elems) {
            if (e.props.empty()) continue;  // an element without properties has no data
            for (uint64_t i = 0; i < e.count; ++i) {
                const std::string what = fmt::format("{} {} of {}", e.name, i, e.count);
                glm::dvec3 p{0.0};
                std::vector<uint32_t> f;
                for (size_t k = 0; k < e.props.size(); ++k) {
                    const auto& pr = e.props[k];
                    if (pr.list) {
                        const int64_t n = b.integer(what + " list count");
                        if (n < 0 || n > (1 << 20)) b.fail(fmt::format("bad list count {}", n));
                        for (int64_t q = 0; q < n; ++q) {
                            if (&e == r.faceEl && static_cast<int>(k) == r.ifc)
                                f.push_back(checkIndex(b, b.integer(what), nv, "vertex"));
                            else
                                b.real(what);
                        }
                    } else {
                        const double v = plyIsInteger(pr.type)
                                             ? static_cast<double>(b.integer(what))
                                             : b.real(what);
                        if (&e == r.vertexEl) setPlyCoordinate(r, k, v, p);
                    }
                }
                if (&e == r.vertexEl) s.points.push_back(p);
                if (&e == r.faceEl) {
                    if (f.size() < 3)
                        b.fail(
                            fmt::format("face {} has {} vertices (need at least 3)", i, f.size()));
                    s.faces.push_back(std::move(f));
                }
            }
        }
    } catch (const InputError& e) {
        const int64_t ln = e.loc().line.value_or(0) + h.lines;
        throw InputError(FileLoc::at(name, ln), e.message());
    }
    return s;
}

// The body of a binary PLY (either byte order); messages give byte offsets.
SurfaceMesh readPlyBinary(const std::string& data, const PlyHeader& h, const PlyRoles& r,
                          const std::string& name) {
    SurfaceMesh s;
    const size_t nv = static_cast<size_t>(r.vertexEl->count);
    const bool be = h.format == PlyFormat::BinBE;
    const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
    size_t off = h.bodyAt;
    auto need = [&](size_t n, const std::string& what) {
        if (off + n > data.size())
            throw InputError(FileLoc(name),
                             fmt::format("byte {}: file ends inside {} (needs {} more bytes, has "
                                         "{})",
                                         off, what, n, data.size() - off));
    };
    for (const auto& e : h.elems) {
        if (e.props.empty()) continue;  // an element without properties has no data
        for (uint64_t i = 0; i < e.count; ++i) {
            glm::dvec3 p{0.0};
            std::vector<uint32_t> f;
            const std::string what = fmt::format("{} {} of {}", e.name, i, e.count);
            for (size_t k = 0; k < e.props.size(); ++k) {
                const auto& pr = e.props[k];
                if (pr.list) {
                    need(plySize(pr.countType), what);
                    const double cn = plyDecode(bytes + off, pr.countType, be);
                    off += plySize(pr.countType);
                    if (cn < 0 || cn > (1 << 20))
                        throw InputError(
                            FileLoc(name),
                            fmt::format("byte {}: {} has bad list count {}", off, what, cn));
                    const auto n = static_cast<size_t>(cn);
                    need(n * plySize(pr.type), what);
                    for (size_t q = 0; q < n; ++q) {
                        const double v = plyDecode(bytes + off, pr.type, be);
                        if (&e == r.faceEl && static_cast<int>(k) == r.ifc) {
                            if (v < 0 || v >= static_cast<double>(nv))
                                throw InputError(
                                    FileLoc(name),
                                    fmt::format("byte {}: {}: vertex index {} out of range [0, {})",
                                                off, what, v, nv));
                            f.push_back(static_cast<uint32_t>(v));
                        }
                        off += plySize(pr.type);
                    }
                } else {
                    need(plySize(pr.type), what);
                    const double v = plyDecode(bytes + off, pr.type, be);
                    if (&e == r.vertexEl) {
                        if (!std::isfinite(v))
                            throw InputError(FileLoc(name),
                                             fmt::format("byte {}: {}: coordinate is {} (expected "
                                                         "a finite number)",
                                                         off, what, v));
                        setPlyCoordinate(r, k, v, p);
                    }
                    off += plySize(pr.type);
                }
            }
            if (&e == r.vertexEl) s.points.push_back(p);
            if (&e == r.faceEl) {
                if (f.size() < 3)
                    throw InputError(
                        FileLoc(name),
                        fmt::format("{} has {} vertices (need at least 3)", what, f.size()));
                s.faces.push_back(std::move(f));
            }
        }
    }
    return s;
}

}  // namespace

SurfaceMesh readPly(const fs::path& file) {
    const std::string name = file.string();
    const std::string data = readAll(file);
    const PlyHeader h = readPlyHeader(data, name);
    const PlyRoles r = plyRoles(h.elems, name);
    return h.format == PlyFormat::Ascii ? readPlyAscii(data, h, r, name)
                                        : readPlyBinary(data, h, r, name);
}

SurfaceMesh readStl(const fs::path& file) {
    const std::string name = file.string();
    const std::string data = readAll(file);
    SurfaceMesh s;
    std::map<std::array<double, 3>, uint32_t> weld;
    auto vertex = [&](const glm::dvec3& p) {
        auto [it, fresh] =
            weld.try_emplace({p.x, p.y, p.z}, static_cast<uint32_t>(s.points.size()));
        if (fresh) s.points.push_back(p);
        return it->second;
    };
    size_t b = 0;
    while (b < data.size() && std::isspace(static_cast<unsigned char>(data[b]))) ++b;
    const bool looksAscii = data.compare(b, 5, "solid") == 0;
    bool binary = false;
    uint32_t count = 0;
    if (data.size() >= 84) {
        count = loadLE<uint32_t>(reinterpret_cast<const unsigned char*>(data.data()) + 80, false);
        binary = 84 + 50 * static_cast<uint64_t>(count) == data.size();
    }
    if (!binary && !looksAscii) {
        if (data.size() < 84)
            throw InputError(FileLoc(name),
                             fmt::format("binary STL needs at least 84 bytes (header + count), "
                                         "file has {}",
                                         data.size()));
        throw InputError(FileLoc(name),
                         fmt::format("binary STL header says {} triangles, which needs {} bytes; "
                                     "file has {}",
                                     count, 84 + 50 * static_cast<uint64_t>(count), data.size()));
    }
    if (binary) {
        const auto* p = reinterpret_cast<const unsigned char*>(data.data());
        for (uint32_t i = 0; i < count; ++i) {
            const size_t off = 84 + 50 * size_t{i};
            std::array<uint32_t, 3> tri{};
            for (size_t k = 0; k < 3; ++k) {
                glm::dvec3 q;
                for (size_t c = 0; c < 3; ++c) {
                    const float v = loadLE<float>(p + off + 12 + 12 * k + 4 * c, false);
                    if (!std::isfinite(v))
                        throw InputError(FileLoc(name),
                                         fmt::format("byte {}: triangle {} has a non-finite "
                                                     "coordinate {}",
                                                     off + 12 + 12 * k + 4 * c, i, v));
                    q[static_cast<int>(c)] = static_cast<double>(v);
                }
                tri[k] = vertex(q);
            }
            s.faces.push_back({tri[0], tri[1], tri[2]});
        }
        return s;
    }
    Tokens t(data, name, 0);
    auto expect = [&](std::string_view word) {
        const std::string_view w = t.next(fmt::format("'{}'", word));
        if (w != word) t.fail(fmt::format("expected '{}', got '{}'", word, w));
    };
    expect("solid");
    t.skipRestOfLine();
    while (true) {
        const std::string_view w = t.next("'facet' or 'endsolid'");
        if (w == "endsolid") break;
        if (w != "facet") t.fail(fmt::format("expected 'facet' or 'endsolid', got '{}'", w));
        expect("normal");
        for (int k = 0; k < 3; ++k) t.real("a normal component");
        expect("outer");
        expect("loop");
        std::array<uint32_t, 3> tri{};
        for (size_t k = 0; k < 3; ++k) {
            expect("vertex");
            const double x = t.real("a vertex coordinate"), y = t.real("a vertex coordinate"),
                         z = t.real("a vertex coordinate");
            tri[k] = vertex({x, y, z});
        }
        expect("endloop");
        expect("endfacet");
        s.faces.push_back({tri[0], tri[1], tri[2]});
    }
    if (s.faces.empty()) t.fail("STL has no facets");
    return s;
}

void writeSurface(const fs::path& file, const SurfaceMesh& s) {
    const std::string e = lower(file.extension().string());
    std::ostringstream out(std::ios::binary);  // written to the file whole, at the end
    if (e == ".off" || e == ".ply") {
        if (e == ".off") {
            out << "OFF\n" << s.points.size() << ' ' << s.faces.size() << " 0\n";
        } else {
            out << "ply\nformat ascii 1.0\nelement vertex " << s.points.size()
                << "\nproperty double x\nproperty double y\nproperty double z\nelement face "
                << s.faces.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
        }
        for (const auto& p : s.points) out << fmt::format("{} {} {}\n", p.x, p.y, p.z);
        for (const auto& f : s.faces) {
            out << f.size();
            for (uint32_t v : f) out << ' ' << v;
            out << '\n';
        }
    } else if (e == ".stl") {
        std::string header(80, ' ');
        header.replace(0, 17, "tetrast surface  ");
        out.write(header.data(), 80);
        uint32_t n = 0;
        for (const auto& f : s.faces) n += static_cast<uint32_t>(f.size() - 2);
        auto put32 = [&](uint32_t v) {
            unsigned char b4[4] = {
                static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
            out.write(reinterpret_cast<const char*>(b4), 4);
        };
        auto putf = [&](double d) { put32(std::bit_cast<uint32_t>(static_cast<float>(d))); };
        put32(n);
        for (const auto& f : s.faces)
            for (size_t k = 1; k + 1 < f.size(); ++k) {
                for (int c = 0; c < 3; ++c) putf(0.0);
                for (uint32_t v : {f[0], f[k], f[k + 1]})
                    for (int c = 0; c < 3; ++c) putf(s.points[v][c]);
                out.write("\0\0", 2);
            }
    } else {
        throw InputError(
            FileLoc(file.string()),
            fmt::format("unknown surface format '{}' (expected .off, .ply or .stl)", e));
    }
    detail::writeFileBytes(file, out.view());
}

}  // namespace tetrast::tetra
