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

// One .msh read: the cursor, the mesh so far and the node id → point index map. Each
// section has its own step; read() dispatches on the section names.
class GmshReader {
  public:
    GmshReader(std::string_view text, std::string file, LoadReport& report)
        : c_(text, file), file_(std::move(file)), report_(report) {}

    TetMesh read();

  private:
    // The "$End..." line that closes the section `name` ("$Nodes" → "$EndNodes").
    void endSection(std::string_view name);
    void readMeshFormat();
    void readNodes();
    void readElements();
    void readElement();
    void readNodeData();
    void skipSection(std::string_view sec);
    uint32_t point(int64_t nid, int64_t element);

    TextCursor c_;
    std::string file_;
    LoadReport& report_;
    TetMesh mesh_;
    bool haveFormat_ = false, haveNodes_ = false, haveElements_ = false;
    std::unordered_map<int64_t, uint32_t> index_;  // node id → point index
};

void GmshReader::endSection(std::string_view name) {
    const std::string want = "$End" + std::string(name.substr(1));
    const std::string_view t = c_.token(want);
    if (t != want) c_.fail(fmt::format("expected {}, found {}", want, quote(t)));
}

void GmshReader::readMeshFormat() {
    const std::string_view ver = c_.token("version number");
    const int64_t type = c_.integer("file type (0 for ASCII)");
    c_.integer("data size");
    if (ver.empty() || ver[0] != '2')
        TETRAST_UNSUPPORTED_AT(FileLoc::at(file_, c_.tokenLine()),
                               fmt::format("Gmsh MSH version {} (save as version 2 ASCII)", ver));
    if (type != 0)
        TETRAST_UNSUPPORTED_AT(FileLoc::at(file_, c_.tokenLine()),
                               "binary Gmsh MSH (save as ASCII)");
    endSection("$MeshFormat");
    haveFormat_ = true;
}

void GmshReader::readNodes() {
    if (!haveFormat_) c_.fail("$Nodes before $MeshFormat");
    if (haveNodes_) c_.fail("a second $Nodes section (one is expected)");
    const int64_t n = c_.integer("number of nodes");
    const int64_t line = c_.tokenLine();
    if (n < 0 || n > int64_t{kNoTet}) c_.fail(fmt::format("number of nodes {} out of range", n));
    readIdNodes(c_, n, line, mesh_, index_);
    endSection("$Nodes");
    haveNodes_ = true;
}

uint32_t GmshReader::point(int64_t nid, int64_t element) {
    const auto it = index_.find(nid);
    if (it == index_.end())
        c_.fail(fmt::format("element {}: node id {} is not in $Nodes", element, nid));
    return it->second;
}

// One element line: id, type, tags, node ids.
void GmshReader::readElement() {
    const int64_t id = c_.integer("element id");
    const int64_t type = c_.integer("element type");
    const int64_t elemLine = c_.tokenLine();
    const int np = nodesPerType(type);
    if (np == 0)
        c_.fail(fmt::format("element {}: unknown element type {}, expected 1..31", id, type));
    const int64_t ntags = c_.integer("number of tags");
    if (ntags < 0 || ntags > 64) c_.fail(fmt::format("number of tags {} out of range", ntags));
    for (int64_t t = 0; t < ntags; ++t) c_.integer("tag");
    uint32_t ids[64];
    for (int k = 0; k < np; ++k) ids[k] = point(c_.integer("node id"), id);
    if (isSurfaceOrLowerGmsh(type)) {
        ++report_.cellsSkipped;
    } else if (type == 4) {
        mesh_.tets.push_back({ids[0], ids[1], ids[2], ids[3]});
    } else if (type >= 5 && type <= 7) {
        // Gmsh hexahedron / prism / pyramid node orders equal VTK's 12 / 13 / 14.
        appendSplitCell(mesh_, static_cast<int>(type) + 7, ids);
    } else {
        TETRAST_UNSUPPORTED_AT(FileLoc::at(file_, elemLine),
                               fmt::format("Gmsh element type {} (second-order 3D elements; use "
                                           "first order, -order 1)",
                                           type));
    }
}

void GmshReader::readElements() {
    if (!haveNodes_) c_.fail("$Elements before $Nodes");
    if (haveElements_) c_.fail("a second $Elements section (one is expected)");
    const int64_t n = c_.integer("number of elements");
    const int64_t line = c_.tokenLine();
    if (n < 0) c_.fail(fmt::format("number of elements {} out of range", n));
    for (int64_t e = 0; e < n; ++e) {
        c_.expectItem(static_cast<size_t>(e), static_cast<size_t>(n), "elements", line);
        readElement();
    }
    endSection("$Elements");
    haveElements_ = true;
}

// A $NodeData view: string tags (the first is the name), real tags, integer tags (time step,
// components, count, ...), then "node-id value..." lines. Only one-component views become
// fields, and they must cover every node.
void GmshReader::readNodeData() {
    if (!haveNodes_) c_.fail("$NodeData before $Nodes");
    const int64_t ns = c_.integer("number of string tags");
    const int64_t tagsLine = c_.tokenLine();
    if (ns < 0) c_.fail(fmt::format("number of string tags {}, expected 0 or more", ns));
    c_.restOfLine();
    std::string name = "node_data";
    for (int64_t s = 0; s < ns; ++s) {
        if (c_.offset() >= c_.size())
            c_.failAt(c_.line(), fmt::format("unexpected end of file: {} of the {} string tags "
                                             "declared at line {} were found",
                                             s, ns, tagsLine));
        std::string_view l = c_.restOfLine();
        while (!l.empty() && (l.front() == ' ' || l.front() == '"')) l.remove_prefix(1);
        while (!l.empty() && (l.back() == ' ' || l.back() == '"')) l.remove_suffix(1);
        if (s == 0 && !l.empty()) name = std::string(l);
    }
    const int64_t nr = c_.integer("number of real tags");
    for (int64_t r = 0; r < nr; ++r) c_.real("real tag");
    const int64_t ni = c_.integer("number of integer tags");
    if (ni < 3)
        c_.fail(
            fmt::format("{} integer tags, expected at least 3 (time step, "
                        "components, count)",
                        ni));
    const int64_t step = c_.integer("time step");
    const int64_t ncomp = c_.integer("number of components");
    const int64_t count = c_.integer("number of values");
    if (ncomp < 1 || ncomp > 9)
        c_.fail(fmt::format("{} components per node, expected 1, 3 or 9", ncomp));
    if (count < 0 || count > static_cast<int64_t>(mesh_.vertexCount()))
        c_.fail(fmt::format("{} node values, expected 0..{} (one per node)", count,
                            mesh_.vertexCount()));
    for (int64_t t = 3; t < ni; ++t) c_.integer("integer tag");
    std::vector<double> values(mesh_.vertexCount(), 0.0);
    std::vector<bool> seen(mesh_.vertexCount(), false);
    for (int64_t i = 0; i < count; ++i) {
        const int64_t nid = c_.integer("node id");
        const auto it = index_.find(nid);
        if (it == index_.end()) c_.fail(fmt::format("node id {} is not in $Nodes", nid));
        for (int64_t k = 0; k < ncomp; ++k) {
            const double v = c_.finiteReal("node value");
            if (k == 0) values[it->second] = v;
        }
        seen[it->second] = true;
    }
    endSection("$NodeData");
    if (ncomp != 1) return;  // vectors and tensors are not scalars
    const auto missing = static_cast<size_t>(std::count(seen.begin(), seen.end(), false));
    if (missing)
        c_.failAt(c_.tokenLine(), fmt::format("$NodeData '{}' has no value for {} of the "
                                              "{} nodes, expected one per node",
                                              name, missing, mesh_.vertexCount()));
    for (const auto& f : mesh_.fields)
        if (f.name == name) name += fmt::format("_{}", step);
    mesh_.fields.push_back({name, std::move(values)});
}

// Any other section ($PhysicalNames, $ElementData, $Periodic, ...): skipped.
void GmshReader::skipSection(std::string_view sec) {
    const std::string want = "$End" + std::string(sec.substr(1));
    const int64_t line = c_.tokenLine();
    bool found = false;
    while (c_.skipSpace())
        if (c_.token(want) == want) {
            found = true;
            break;
        }
    if (!found) c_.failAt(line, fmt::format("section {} has no {}", sec, want));
}

TetMesh GmshReader::read() {
    while (c_.skipSpace()) {
        const std::string_view sec = c_.token("section");
        if (sec.empty() || sec[0] != '$')
            c_.fail(fmt::format("expected a section such as $Nodes, found {}", quote(sec)));
        if (sec == "$MeshFormat")
            readMeshFormat();
        else if (sec == "$Nodes")
            readNodes();
        else if (sec == "$Elements")
            readElements();
        else if (sec == "$NodeData")
            readNodeData();
        else
            skipSection(sec);
    }
    if (!haveElements_) throw InputError(FileLoc(file_), "no $Elements section");
    mesh_.activeField = 0;
    report_.tetsRead = mesh_.tetCount();
    return std::move(mesh_);
}

}  // namespace

TetMesh readGmsh(const std::filesystem::path& file, const LoadOptions&, LoadReport& report) {
    const std::string text = readFileBytes(file);
    GmshReader r(text, file.string(), report);
    return r.read();
}

}  // namespace tetrast::tetra::detail
