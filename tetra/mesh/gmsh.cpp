// Gmsh MSH 2.x ASCII reader (Gmsh reference manual, "MSH file format version 2 (Legacy)").
// $Nodes (any node ids), $Elements: tetrahedra kept; hexahedra, prisms and pyramids split
// conformingly (same node orders as VTK); 0-2D elements skipped and counted; second-order
// 3D elements unsupported (their edges may be curved). $NodeData views with one component
// become point fields named by their first string tag (a repeated name gets "_<step>").
// Other sections are skipped. MSH 4 and binary MSH are unsupported.
#include <fmt/format.h>

#include <algorithm>
#include <unordered_map>

#include "tetra/mesh/io_detail.h"

namespace tetrast::tetra::detail {

namespace {

// Nodes per element type (MSH 2 types 1..31); 0 = unknown.
int nodesPerType(int64_t t) {
    static const int kNodes[] = {0, 2,  3,  4,  4, 8,  6,  5,  3,  6,  9, 10, 27, 18, 14, 1,
                                 8, 20, 15, 13, 9, 10, 12, 15, 15, 21, 4, 5,  6,  20, 35, 56};
    return t >= 1 && t <= 31 ? kNodes[t] : 0;
}

bool isSurfaceOrLowerGmsh(int64_t t) {
    switch (t) {
        case 1:
        case 2:
        case 3:
        case 8:
        case 9:
        case 10:
        case 15:
        case 16:
        case 20:
        case 21:
        case 22:
        case 23:
        case 24:
        case 25:
        case 26:
        case 27:
        case 28:
            return true;
        default:
            return false;
    }
}

}  // namespace

TetMesh readGmsh(const std::filesystem::path& file, const LoadOptions&, LoadReport& report) {
    const std::string text = readFileBytes(file);
    TextCursor c(text, file.string());
    TetMesh mesh;
    bool haveFormat = false, haveNodes = false, haveElements = false;
    std::unordered_map<int64_t, uint32_t> index;  // node id → point index
    auto endSection = [&](std::string_view name) {
        const std::string want = "$End" + std::string(name.substr(1));
        const std::string_view t = c.token(want);
        if (t != want) c.fail(fmt::format("expected {}, found {}", want, quote(t)));
    };
    while (c.skipSpace()) {
        const std::string_view sec = c.token("section");
        if (sec.empty() || sec[0] != '$')
            c.fail(fmt::format("expected a section such as $Nodes, found {}", quote(sec)));
        if (sec == "$MeshFormat") {
            const std::string_view ver = c.token("version number");
            const int64_t type = c.integer("file type (0 for ASCII)");
            c.integer("data size");
            if (ver.empty() || ver[0] != '2')
                TETRAST_UNSUPPORTED(
                    fmt::format("{}:{}: Gmsh MSH version {} (save as version 2 "
                                "ASCII)",
                                file.string(), c.tokenLine(), ver));
            if (type != 0)
                TETRAST_UNSUPPORTED(fmt::format("{}:{}: binary Gmsh MSH (save as ASCII)",
                                                file.string(), c.tokenLine()));
            endSection(sec);
            haveFormat = true;
        } else if (sec == "$Nodes") {
            if (!haveFormat) c.fail("$Nodes before $MeshFormat");
            if (haveNodes) c.fail("a second $Nodes section (one is expected)");
            const int64_t n = c.integer("number of nodes");
            const int64_t line = c.tokenLine();
            if (n < 0 || n > int64_t{kNoTet})
                c.fail(fmt::format("number of nodes {} out of range", n));
            readIdNodes(c, n, line, mesh, index);
            endSection(sec);
            haveNodes = true;
        } else if (sec == "$Elements") {
            if (!haveNodes) c.fail("$Elements before $Nodes");
            if (haveElements) c.fail("a second $Elements section (one is expected)");
            const int64_t n = c.integer("number of elements");
            const int64_t line = c.tokenLine();
            if (n < 0) c.fail(fmt::format("number of elements {} out of range", n));
            for (int64_t e = 0; e < n; ++e) {
                if (!c.skipSpace())
                    c.failAt(c.line(), fmt::format("unexpected end of file: {} of the {} "
                                                   "elements declared at line {} were found",
                                                   e, n, line));
                const int64_t id = c.integer("element id");
                const int64_t type = c.integer("element type");
                const int64_t elemLine = c.tokenLine();
                const int np = nodesPerType(type);
                if (np == 0)
                    c.fail(fmt::format("element {}: unknown element type {}, expected 1..31", id,
                                       type));
                const int64_t ntags = c.integer("number of tags");
                if (ntags < 0 || ntags > 64)
                    c.fail(fmt::format("number of tags {} out of range", ntags));
                for (int64_t t = 0; t < ntags; ++t) c.integer("tag");
                uint32_t ids[64];
                for (int k = 0; k < np; ++k) {
                    const int64_t nid = c.integer("node id");
                    const auto it = index.find(nid);
                    if (it == index.end())
                        c.fail(fmt::format("element {}: node id {} is not in $Nodes", id, nid));
                    ids[k] = it->second;
                }
                if (isSurfaceOrLowerGmsh(type)) {
                    ++report.cellsSkipped;
                } else if (type == 4) {
                    mesh.tets.push_back({ids[0], ids[1], ids[2], ids[3]});
                } else if (type >= 5 && type <= 7) {
                    // Gmsh hexahedron / prism / pyramid node orders equal VTK's 12 / 13 / 14.
                    appendSplitCell(mesh, static_cast<int>(type) + 7, ids);
                } else {
                    TETRAST_UNSUPPORTED(
                        fmt::format("{}:{}: Gmsh element type {} (second-order "
                                    "3D elements; use first order, -order 1)",
                                    file.string(), elemLine, type));
                }
            }
            endSection(sec);
            haveElements = true;
        } else if (sec == "$NodeData") {
            if (!haveNodes) c.fail("$NodeData before $Nodes");
            const int64_t ns = c.integer("number of string tags");
            c.restOfLine();
            std::string name = "node_data";
            for (int64_t s = 0; s < ns; ++s) {
                std::string_view l = c.restOfLine();
                while (!l.empty() && (l.front() == ' ' || l.front() == '"')) l.remove_prefix(1);
                while (!l.empty() && (l.back() == ' ' || l.back() == '"')) l.remove_suffix(1);
                if (s == 0 && !l.empty()) name = std::string(l);
            }
            const int64_t nr = c.integer("number of real tags");
            for (int64_t r = 0; r < nr; ++r) c.real("real tag");
            const int64_t ni = c.integer("number of integer tags");
            if (ni < 3)
                c.fail(
                    fmt::format("{} integer tags, expected at least 3 (time step, "
                                "components, count)",
                                ni));
            const int64_t step = c.integer("time step");
            const int64_t ncomp = c.integer("number of components");
            const int64_t count = c.integer("number of values");
            for (int64_t t = 3; t < ni; ++t) c.integer("integer tag");
            std::vector<double> values(mesh.vertexCount(), 0.0);
            std::vector<bool> seen(mesh.vertexCount(), false);
            for (int64_t i = 0; i < count; ++i) {
                const int64_t nid = c.integer("node id");
                const auto it = index.find(nid);
                if (it == index.end()) c.fail(fmt::format("node id {} is not in $Nodes", nid));
                for (int64_t k = 0; k < ncomp; ++k) {
                    const double v = c.finiteReal("node value");
                    if (k == 0) values[it->second] = v;
                }
                seen[it->second] = true;
            }
            endSection(sec);
            if (ncomp != 1) continue;  // vectors and tensors are not scalars
            const auto missing = static_cast<size_t>(std::count(seen.begin(), seen.end(), false));
            if (missing)
                c.failAt(c.tokenLine(), fmt::format("$NodeData '{}' has no value for {} of the "
                                                    "{} nodes, expected one per node",
                                                    name, missing, mesh.vertexCount()));
            for (const auto& f : mesh.fields)
                if (f.name == name) name += fmt::format("_{}", step);
            mesh.fields.push_back({name, std::move(values)});
        } else {
            // Any other section ($PhysicalNames, $ElementData, $Periodic, ...): skipped.
            const std::string want = "$End" + std::string(sec.substr(1));
            const int64_t line = c.tokenLine();
            bool found = false;
            while (c.skipSpace())
                if (c.token(want) == want) {
                    found = true;
                    break;
                }
            if (!found) c.failAt(line, fmt::format("section {} has no {}", sec, want));
        }
    }
    if (!haveElements) throw InputError(FileLoc(file.string()), "no $Elements section");
    mesh.activeField = 0;
    report.tetsRead = mesh.tetCount();
    return mesh;
}

}  // namespace tetrast::tetra::detail
