// Structured grids split into tetrahedra (tetra/mesh/structured.h): the 5- and 6-tet
// hexahedron splits, their application to a whole grid, and regular grids.
#include "tetra/mesh/structured.h"

#include <fmt/format.h>

#include <utility>

#include "core/error.h"
#include "core/limits.h"

namespace tetrast::tetra {

std::vector<Tet> splitHexahedron(const std::array<uint32_t, 8>& c, int split, bool odd) {
    // Corner names: c[a + 2b + 4d] = point (i+a, j+b, k+d).
    enum { c000, c100, c010, c110, c001, c101, c011, c111 };
    if (split == 5) {
        if (!odd)
            return {{c[c000], c[c110], c[c101], c[c011]},
                    {c[c100], c[c000], c[c110], c[c101]},
                    {c[c010], c[c000], c[c110], c[c011]},
                    {c[c001], c[c000], c[c101], c[c011]},
                    {c[c111], c[c110], c[c101], c[c011]}};
        return {{c[c100], c[c010], c[c001], c[c111]},
                {c[c000], c[c100], c[c010], c[c001]},
                {c[c110], c[c100], c[c010], c[c111]},
                {c[c101], c[c100], c[c001], c[c111]},
                {c[c011], c[c010], c[c001], c[c111]}};
    }
    if (split == 6) {
        // Six tets around the c000–c111 diagonal: one per axis order (e1, e2, e3).
        const int e[3] = {1, 2, 4};
        const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        std::vector<Tet> out;
        for (const auto& p : perms) {
            const int a = e[p[0]], b = a + e[p[1]];
            out.push_back({c[c000], c[static_cast<size_t>(a)], c[static_cast<size_t>(b)], c[c111]});
        }
        return out;
    }
    throw InputError("split must be 5 or 6 tets per hexahedron, got " + std::to_string(split));
}

void requireGridMemory(size_t ni, size_t nj, size_t nk, int split, size_t fields,
                       const FileLoc& loc) {
    const size_t points = checkedProduct({ni, nj, nk}, loc, "grid points");
    requireMemory(points, 8 * (3 + fields), loc, "points");
    const size_t cells = checkedProduct({ni - 1, nj - 1, nk - 1}, loc, "grid cells");
    requireMemory(checkedMul(cells, static_cast<size_t>(split), loc, "grid tets"), sizeof(Tet), loc,
                  "tets");
}

void requireMonotonicAxis(std::span<const double> axis, char name, const FileLoc& loc) {
    if (axis.size() < 2) return;
    const bool up = axis[1] > axis[0];
    for (size_t i = 1; i < axis.size(); ++i)
        if (up ? !(axis[i] > axis[i - 1]) : !(axis[i] < axis[i - 1]))
            throw InputError(
                loc, fmt::format("{} coordinate {} ({}) does not continue the {} "
                                 "order of the axis after {}; expected strictly "
                                 "monotonic coordinates (a fold makes cells overlap)",
                                 name, i, axis[i], up ? "increasing" : "decreasing", axis[i - 1]));
}

void appendStructuredTets(TetMesh& mesh, const GridDims& d, int split) {
    if (d.ni < 2 || d.nj < 2 || d.nk < 2)
        throw InputError("structured grid needs at least 2 points per axis");
    TETRAST_CHECK_EQ(mesh.vertexCount(), d.pointCount());
    if (split != 5 && split != 6)
        throw InputError("split must be 5 or 6 tets per hexahedron, got " + std::to_string(split));
    auto id = [&](uint32_t i, uint32_t j, uint32_t k) {
        return static_cast<uint32_t>(i + size_t{d.ni} * (j + size_t{d.nj} * k));
    };
    mesh.tets.reserve(mesh.tets.size() + d.cellCount() * static_cast<size_t>(split));
    for (uint32_t k = 0; k + 1 < d.nk; ++k)
        for (uint32_t j = 0; j + 1 < d.nj; ++j)
            for (uint32_t i = 0; i + 1 < d.ni; ++i) {
                const std::array<uint32_t, 8> corner = {
                    id(i, j, k),         id(i + 1, j, k),        id(i, j + 1, k),
                    id(i + 1, j + 1, k), id(i, j, k + 1),        id(i + 1, j, k + 1),
                    id(i, j + 1, k + 1), id(i + 1, j + 1, k + 1)};
                for (Tet t : splitHexahedron(corner, split, ((i + j + k) & 1u) != 0)) {
                    mesh.tets.push_back(t);
                    if (mesh.signedVolume(mesh.tets.size() - 1) < 0.0)
                        std::swap(mesh.tets.back()[2], mesh.tets.back()[3]);
                }
            }
}

TetMesh makeGrid(const GridDims& d, const glm::dvec3& lo, const glm::dvec3& hi, int split) {
    if (d.ni < 2 || d.nj < 2 || d.nk < 2) throw InputError("grid needs at least 2 points per axis");
    TetMesh m;
    m.x.reserve(d.pointCount());
    m.y.reserve(d.pointCount());
    m.z.reserve(d.pointCount());
    auto coord = [](double a, double b, uint32_t i, uint32_t n) {
        // Exact end points; interior points by the lerp with i/(n−1).
        if (i == 0) return a;
        if (i == n - 1) return b;
        return a + (b - a) * (static_cast<double>(i) / static_cast<double>(n - 1));
    };
    for (uint32_t k = 0; k < d.nk; ++k)
        for (uint32_t j = 0; j < d.nj; ++j)
            for (uint32_t i = 0; i < d.ni; ++i)
                m.addVertex({coord(lo.x, hi.x, i, d.ni), coord(lo.y, hi.y, j, d.nj),
                             coord(lo.z, hi.z, k, d.nk)});
    appendStructuredTets(m, d, split);
    return m;
}

}  // namespace tetrast::tetra
