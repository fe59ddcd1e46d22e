// AVS UCD ASCII reader (.inp; AVS/Express "UCD file format"): header "nnodes ncells
// nnode_data ncell_data nmodel_data", node lines "id x y z", cell lines "id material type
// n1 n2 ...", then node data: "ncomp size1 size2 ...", one "label, unit" line per
// component, and one "id v1 v2 ..." line per node. Components of size 1 become point fields
// named by their label. Cells: tet kept; hex and prism split conformingly (same face
// structure as VTK's); pyr has its apex first in UCD; pt, line, tri and quad are skipped
// and counted. Cell data is skipped. Single-step files only ("data" keyword files are
// unsupported).
#include <fmt/format.h>

#include <unordered_map>

#include "core/limits.h"
#include "tetra/mesh/io_detail.h"

namespace tetrast::tetra::detail {

namespace {

// The node data header "ncomp size1 size2 ...": every component has at least one value and
// the sizes add up to the header's node data count `nnd`.
std::vector<int64_t> readComponentSizes(TextCursor& c, int64_t nnd) {
    const int64_t ncomp = c.integer("number of node data components");
    const int64_t line = c.tokenLine();
    if (ncomp < 1 || ncomp > nnd)
        c.fail(
            fmt::format("{} node data components, expected 1..{} (the header's node "
                        "data count)",
                        ncomp, nnd));
    std::vector<int64_t> sizes(static_cast<size_t>(ncomp));
    int64_t total = 0;
    for (auto& s : sizes) {
        s = c.integer("component size");
        if (s < 1 || s > nnd - total)
            c.fail(
                fmt::format("component size {}, expected 1..{} (the header declares {} "
                            "node data values, {} used by the components before)",
                            s, nnd - total, nnd, total));
        total += s;
    }
    if (total != nnd)
        c.failAt(line, fmt::format("component sizes add up to {}, but the header declares {} "
                                   "node data values",
                                   total, nnd));
    return sizes;
}

}  // namespace

TetMesh readAvsUcd(const std::filesystem::path& file, const LoadOptions&, LoadReport& report) {
    const std::string text = readFileBytes(file);
    TextCursor c(text, file.string(), '#');
    if (c.skipSpace() && iequals(c.peek(), "data"))
        TETRAST_UNSUPPORTED_AT(FileLoc::at(file.string(), c.line()), "multi-step AVS UCD files");
    const int64_t nn = c.integer("number of nodes");
    const int64_t headerLine = c.tokenLine();
    const int64_t nc = c.integer("number of cells");
    const int64_t nnd = c.integer("number of node data components");
    const int64_t ncd = c.integer("number of cell data components");
    c.integer("number of model data components");
    if (nn < 0 || nn > int64_t{kNoTet} || nc < 0 || nnd < 0 || ncd < 0)
        c.failAt(headerLine,
                 fmt::format("header counts {} {} {} {} out of range", nn, nc, nnd, ncd));
    TetMesh mesh;
    std::unordered_map<int64_t, uint32_t> index;
    readIdNodes(c, nn, headerLine, mesh, index);
    auto node = [&](int64_t cell) {
        const int64_t id = c.integer("node id");
        const auto it = index.find(id);
        if (it == index.end())
            c.fail(fmt::format("cell {}: node id {} is not among the nodes", cell, id));
        return it->second;
    };
    for (int64_t e = 0; e < nc; ++e) {
        c.expectItem(static_cast<size_t>(e), static_cast<size_t>(nc), "cells", headerLine);
        const int64_t id = c.integer("cell id");
        c.integer("material id");
        const std::string_view type = c.token("cell type");
        uint32_t v[8];
        if (type == "tet") {
            for (int k = 0; k < 4; ++k) v[k] = node(id);
            mesh.tets.push_back({v[0], v[1], v[2], v[3]});
        } else if (type == "hex") {
            for (int k = 0; k < 8; ++k) v[k] = node(id);
            appendSplitCell(mesh, 12, v);
        } else if (type == "prism") {
            for (int k = 0; k < 6; ++k) v[k] = node(id);
            appendSplitCell(mesh, 13, v);
        } else if (type == "pyr") {
            const uint32_t apex = node(id);
            for (int k = 0; k < 4; ++k) v[k] = node(id);
            v[4] = apex;
            appendSplitCell(mesh, 14, v);
        } else if (type == "pt" || type == "line" || type == "tri" || type == "quad") {
            const int np = type == "pt" ? 1 : type == "line" ? 2 : type == "tri" ? 3 : 4;
            for (int k = 0; k < np; ++k) node(id);
            ++report.cellsSkipped;
        } else {
            c.fail(
                fmt::format("cell {}: unknown cell type {}, expected pt, line, tri, quad, tet, "
                            "pyr, prism or hex",
                            id, quote(type)));
        }
    }
    if (nnd > 0) {
        c.skipSpace();
        const int64_t line = c.line();  // of the component header
        const std::vector<int64_t> sizes = readComponentSizes(c, nnd);
        const auto ncomp = static_cast<int64_t>(sizes.size());
        c.restOfLine();
        std::vector<std::string> labels;
        for (int64_t k = 0; k < ncomp; ++k) {
            std::string_view l = c.restOfLine();
            l = l.substr(0, l.find(','));
            while (!l.empty() && (l.front() == ' ' || l.front() == '\t')) l.remove_prefix(1);
            while (!l.empty() && (l.back() == ' ' || l.back() == '\t')) l.remove_suffix(1);
            labels.emplace_back(l.empty() ? fmt::format("data_{}", k) : std::string(l));
        }
        const size_t np = mesh.vertexCount();
        const FileLoc at = FileLoc::at(file.string(), line);
        c.requireRoom(np,
                      checkedMul(2, checkedAdd(1, static_cast<size_t>(nnd), at, "node data"), at,
                                 "node data"),
                      "node data lines");
        requireMemory(checkedMul(np, static_cast<size_t>(nnd), at, "node data values"),
                      sizeof(double), at, "node data values");
        std::vector<std::vector<double>> vals(static_cast<size_t>(nnd), std::vector<double>(np));
        std::vector<bool> seen(np, false);
        for (size_t i = 0; i < np; ++i) {
            if (!c.skipSpace())
                c.failAt(c.line(), fmt::format("unexpected end of file: node data for {} of the "
                                               "{} nodes were found",
                                               i, np));
            const int64_t id = c.integer("node id");
            const auto it = index.find(id);
            if (it == index.end()) c.fail(fmt::format("node data for unknown node id {}", id));
            if (seen[it->second]) c.fail(fmt::format("node data for node id {} given twice", id));
            seen[it->second] = true;
            for (auto& v : vals) v[it->second] = c.finiteReal("node data value");
        }
        size_t col = 0;
        for (size_t k = 0; k < sizes.size(); ++k) {
            const auto s = static_cast<size_t>(sizes[k]);
            for (size_t j = 0; j < s; ++j)
                mesh.fields.push_back({s == 1 ? labels[k] : fmt::format("{}_{}", labels[k], j),
                                       std::move(vals[col + j])});
            col += s;
        }
    }
    // Cell data (and anything after it) is not needed; it is not parsed.
    report.tetsRead = mesh.tetCount();
    return mesh;
}

}  // namespace tetrast::tetra::detail
