// TetGen .node/.ele reader and writer (TetGen manual §5.2.1 .node, §5.2.4 .ele).
// Either file of the pair may be named. Numbering starts at the first point's index (0 or
// 1) and must be consecutive. Point attributes become scalar fields ("attribute_0", ... or
// the names of a "# attributes: a b c" comment, which our writer emits); boundary markers
// and tet region attributes are read and ignored. 10-node (second-order) tets keep their
// 4 corners: TetGen's -o2 places the extra nodes at the edge midpoints, so the linear tet
// is the same geometry.
#include <fmt/format.h>

#include <cmath>

#include "core/limits.h"
#include "tetra/mesh/io_detail.h"

namespace tetrast::tetra::detail {

namespace {

// Field names from a "# attributes: a b c" comment line, if present.
std::vector<std::string> attributeNames(std::string_view text) {
    const std::string_view key = "# attributes:";
    size_t p = 0;
    while ((p = text.find(key, p)) != std::string_view::npos) {
        if (p == 0 || text[p - 1] == '\n') break;
        p += key.size();
    }
    std::vector<std::string> names;
    if (p == std::string_view::npos) return names;
    p += key.size();
    const size_t e = std::min(text.find('\n', p), text.size());
    TextCursor c(text.substr(p, e - p), "");
    while (c.skipSpace()) {
        const std::string n = decodeName(c.token("name"));
        names.push_back(n);
    }
    return names;
}

void noMoreOnLine(TextCursor& c, const char* record) {
    if (c.lineHasMore()) {
        const std::string_view t = c.token("");
        c.fail(fmt::format("unexpected extra value {} on the {} line", quote(t), record));
    }
}

int64_t optionalHeaderInt(TextCursor& c, int64_t dflt, const char* what) {
    return c.lineHasMore() ? c.integer(what) : dflt;
}

}  // namespace

TetMesh readTetgen(const std::filesystem::path& file, const LoadOptions&, LoadReport& report) {
    std::filesystem::path nodeFile = file, eleFile = file;
    nodeFile.replace_extension(".node");
    eleFile.replace_extension(".ele");
    for (const auto& f : {nodeFile, eleFile})
        if (!std::filesystem::exists(f))
            throw InputError(FileLoc(file.string()),
                             "TetGen mesh needs both .node and .ele; missing " + f.string());
    TetMesh mesh;
    int64_t base = 0;
    size_t np = 0;
    {
        const std::string text = readFileBytes(nodeFile);
        TextCursor c(text, nodeFile.string(), '#');
        const int64_t n = c.integer("number of points");
        const int64_t headerLine = c.tokenLine();
        const int64_t dim = optionalHeaderInt(c, 3, "dimension");
        const int64_t nattr = optionalHeaderInt(c, 0, "number of attributes");
        const int64_t markers = optionalHeaderInt(c, 0, "boundary marker flag (0 or 1)");
        noMoreOnLine(c, ".node header");
        if (n < 0 || n > int64_t{kNoTet})
            c.failAt(headerLine, fmt::format("number of points {} out of range", n));
        if (dim != 3) c.failAt(headerLine, fmt::format("dimension {}, expected 3", dim));
        if (nattr < 0 || nattr > 1000)
            c.failAt(headerLine, fmt::format("number of attributes {} out of range", nattr));
        if (markers != 0 && markers != 1)
            c.failAt(headerLine, fmt::format("boundary marker flag {}, expected 0 or 1", markers));
        np = static_cast<size_t>(n);
        c.requireRoom(np, 2 * static_cast<size_t>(4 + nattr + markers), "points");
        requireMemory(np, 8 * static_cast<size_t>(3 + nattr),
                      FileLoc::at(nodeFile.string(), headerLine), "points and attributes");
        mesh.x.resize(np);
        mesh.y.resize(np);
        mesh.z.resize(np);
        std::vector<std::vector<double>> attr(static_cast<size_t>(nattr), std::vector<double>(np));
        for (size_t i = 0; i < np; ++i) {
            c.expectItem(i, np, "points", headerLine);
            const int64_t idx = c.integer("point index");
            if (i == 0) {
                if (idx != 0 && idx != 1)
                    c.fail(fmt::format("first point index {}, expected 0 or 1", idx));
                base = idx;
            } else if (idx != base + static_cast<int64_t>(i)) {
                c.fail(
                    fmt::format("point index {}, expected {} (points are numbered "
                                "consecutively)",
                                idx, base + static_cast<int64_t>(i)));
            }
            mesh.x[i] = c.finiteReal("x coordinate");
            mesh.y[i] = c.finiteReal("y coordinate");
            mesh.z[i] = c.finiteReal("z coordinate");
            for (auto& a : attr) a[i] = c.finiteReal("point attribute");
            if (markers) c.integer("boundary marker");
            noMoreOnLine(c, "point");
        }
        if (c.skipSpace())
            c.failAt(c.line(), fmt::format("unexpected data {} after the {} points declared at "
                                           "line {}",
                                           quote(c.peek()), np, headerLine));
        std::vector<std::string> names = attributeNames(text);
        if (names.size() != attr.size()) names.clear();
        for (size_t a = 0; a < attr.size(); ++a)
            mesh.fields.push_back(
                {names.empty() ? fmt::format("attribute_{}", a) : names[a], std::move(attr[a])});
    }
    {
        const std::string text = readFileBytes(eleFile);
        TextCursor c(text, eleFile.string(), '#');
        const int64_t n = c.integer("number of tets");
        const int64_t headerLine = c.tokenLine();
        const int64_t npt = optionalHeaderInt(c, 4, "nodes per tet (4 or 10)");
        const int64_t nattr = optionalHeaderInt(c, 0, "number of region attributes");
        noMoreOnLine(c, ".ele header");
        if (n < 0 || n > int64_t{kNoTet})
            c.failAt(headerLine, fmt::format("number of tets {} out of range", n));
        if (npt != 4 && npt != 10)
            c.failAt(headerLine, fmt::format("{} nodes per tet, expected 4 or 10", npt));
        if (nattr < 0 || nattr > 1000)
            c.failAt(headerLine, fmt::format("number of region attributes {} out of range", nattr));
        const size_t nt = static_cast<size_t>(n);
        c.requireRoom(nt, 2 * static_cast<size_t>(1 + npt + nattr), "tets");
        requireMemory(nt, sizeof(Tet), FileLoc::at(eleFile.string(), headerLine), "tets");
        mesh.tets.resize(nt);
        int64_t first = 0;
        for (size_t t = 0; t < nt; ++t) {
            c.expectItem(t, nt, "tets", headerLine);
            const int64_t idx = c.integer("tet index");
            if (t == 0)
                first = idx;
            else if (idx != first + static_cast<int64_t>(t))
                c.fail(fmt::format("tet index {}, expected {} (tets are numbered consecutively)",
                                   idx, first + static_cast<int64_t>(t)));
            for (int k = 0; k < npt; ++k) {
                const int64_t v = c.integer("vertex index");
                if (v < base || v >= base + static_cast<int64_t>(np))
                    c.fail(
                        fmt::format("vertex index {} of tet {} is out of range, expected "
                                    "{}..{} ({} points in {})",
                                    v, idx, base, base + static_cast<int64_t>(np) - 1, np,
                                    nodeFile.filename().string()));
                if (k < 4) mesh.tets[t][static_cast<size_t>(k)] = static_cast<uint32_t>(v - base);
            }
            for (int64_t a = 0; a < nattr; ++a) c.real("region attribute");
            noMoreOnLine(c, "tet");
        }
        if (c.skipSpace())
            c.failAt(c.line(), fmt::format("unexpected data {} after the {} tets declared at "
                                           "line {}",
                                           quote(c.peek()), nt, headerLine));
    }
    report.tetsRead = mesh.tetCount();
    return mesh;
}

void writeTetgen(const std::filesystem::path& nodeFile, const std::filesystem::path& eleFile,
                 const TetMesh& mesh) {
    fmt::memory_buffer out;
    auto it = std::back_inserter(out);
    fmt::format_to(it, "# TetGen .node written by tetrast (0-based)\n");
    if (!mesh.fields.empty()) {
        fmt::format_to(it, "# attributes:");
        for (const auto& f : mesh.fields) fmt::format_to(it, " {}", encodeName(f.name));
        fmt::format_to(it, "\n");
    }
    fmt::format_to(it, "{} 3 {} 0\n", mesh.vertexCount(), mesh.fields.size());
    for (size_t i = 0; i < mesh.vertexCount(); ++i) {
        // {} prints the shortest representation that reads back to the same double.
        fmt::format_to(it, "{} {} {} {}", i, mesh.x[i], mesh.y[i], mesh.z[i]);
        for (const auto& f : mesh.fields) fmt::format_to(it, " {}", f.values[i]);
        fmt::format_to(it, "\n");
    }
    writeFileBytes(nodeFile, std::string_view(out.data(), out.size()));
    out.clear();
    fmt::format_to(it, "# TetGen .ele written by tetrast (0-based)\n{} 4 0\n", mesh.tetCount());
    for (size_t t = 0; t < mesh.tetCount(); ++t) {
        const Tet& v = mesh.tets[t];
        fmt::format_to(it, "{} {} {} {} {}\n", t, v[0], v[1], v[2], v[3]);
    }
    writeFileBytes(eleFile, std::string_view(out.data(), out.size()));
}

}  // namespace tetrast::tetra::detail
