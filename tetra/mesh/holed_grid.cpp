// The holed grid's geometry (tetra/mesh/generators.h: makeHoledGrid): a box-shaped volume with
// a box or cylindrical hole through it along z, as a structured grid split into tets.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/vec2.hpp>
#include <utility>

#include "core/error.h"
#include "tetra/mesh/generators.h"

namespace tetrast::tetra {

namespace {

// Appends the tets of the hexahedron with corners (a + da, b + db, k + dk) of the index
// function `id`, positively oriented, split with the parity of a + b + k.
template <class Id>
void appendHex(TetMesh& m, int split, uint32_t a, uint32_t b, uint32_t k, Id id) {
    const std::array<uint32_t, 8> c = {
        id(a, b, k),     id(a + 1, b, k),     id(a, b + 1, k),     id(a + 1, b + 1, k),
        id(a, b, k + 1), id(a + 1, b, k + 1), id(a, b + 1, k + 1), id(a + 1, b + 1, k + 1)};
    for (Tet t : splitHexahedron(c, split, ((a + b + k) & 1u) != 0)) {
        m.tets.push_back(t);
        if (m.signedVolume(m.tets.size() - 1) < 0.0) std::swap(m.tets.back()[2], m.tets.back()[3]);
    }
}

double lerpIndex(double a, double b, uint32_t i, uint32_t n) {
    if (i == 0) return a;
    if (i == n - 1) return b;
    return a + (b - a) * (static_cast<double>(i) / static_cast<double>(n - 1));
}

// The regular grid without the cells around the z axis of the box; vertices compacted.
TetMesh boxHoleGrid(const HoledGridParams& p) {
    const GridDims& n = p.n;
    const glm::dvec3 c = (p.lo + p.hi) * 0.5;
    const double h = 0.5 * std::min(p.hi.x - p.lo.x, p.hi.y - p.lo.y), r = p.holeSize * h;
    auto x = [&](uint32_t i) { return lerpIndex(p.lo.x, p.hi.x, i, n.ni); };
    auto y = [&](uint32_t j) { return lerpIndex(p.lo.y, p.hi.y, j, n.nj); };
    auto inHole = [&](uint32_t i, uint32_t j) {
        return std::abs(0.5 * (x(i) + x(i + 1)) - c.x) < r &&
               std::abs(0.5 * (y(j) + y(j + 1)) - c.y) < r;
    };
    size_t holeCells = 0;
    for (uint32_t j = 0; j + 1 < n.nj; ++j)
        for (uint32_t i = 0; i + 1 < n.ni; ++i) {
            if (!inHole(i, j)) continue;
            ++holeCells;
            if (i == 0 || j == 0 || i + 2 == n.ni || j + 2 == n.nj)
                throw InputError(fmt::format(
                    "holed_grid: a box hole of size {} leaves no cell ring around it on a "
                    "{}x{} grid (expected a smaller hole_size or more points)",
                    p.holeSize, n.ni, n.nj));
        }
    if (holeCells == 0)
        throw InputError(fmt::format(
            "holed_grid: a box hole of size {} removes no cell of a {}x{} grid (expected a "
            "larger hole_size or more points)",
            p.holeSize, n.ni, n.nj));
    TetMesh m;
    std::vector<uint32_t> vid(n.pointCount(), kNoTet);
    auto id = [&](uint32_t i, uint32_t j, uint32_t k) {
        uint32_t& v = vid[i + size_t{n.ni} * (j + size_t{n.nj} * k)];
        if (v == kNoTet) {
            v = static_cast<uint32_t>(m.vertexCount());
            m.addVertex({x(i), y(j), lerpIndex(p.lo.z, p.hi.z, k, n.nk)});
        }
        return v;
    };
    for (uint32_t k = 0; k + 1 < n.nk; ++k)
        for (uint32_t j = 0; j + 1 < n.nj; ++j)
            for (uint32_t i = 0; i + 1 < n.ni; ++i)
                if (!inHole(i, j)) appendHex(m, p.split, i, j, k, id);
    return m;
}

// The O-grid: a around (periodic), b from the circle to the box side, k along z.
TetMesh cylinderHoleGrid(const HoledGridParams& p) {
    const GridDims& n = p.n;
    if (n.ni < 8 || n.ni % 4 != 0)
        throw InputError(fmt::format(
            "holed_grid: a cylinder hole needs a multiple of 4 (>= 8) points around, got {}",
            n.ni));
    const glm::dvec3 c = (p.lo + p.hi) * 0.5;
    const double hx = 0.5 * (p.hi.x - p.lo.x), hy = 0.5 * (p.hi.y - p.lo.y);
    const double r = p.holeSize * std::min(hx, hy);
    const uint32_t side = n.ni / 4;
    // The box outline counter-clockwise from the corner (+x, −y), side/4 segments per side.
    const glm::dvec2 corner[5] = {{hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
    std::vector<glm::dvec2> outer(n.ni), inner(n.ni);
    for (uint32_t a = 0; a < n.ni; ++a) {
        const uint32_t s = a / side, t = a % side;
        const glm::dvec2 q =
            corner[s] + (corner[s + 1] - corner[s]) * (static_cast<double>(t) / side);
        outer[a] = q;
        inner[a] = q * (r / std::sqrt(q.x * q.x + q.y * q.y));
    }
    TetMesh m;
    for (uint32_t k = 0; k < n.nk; ++k)
        for (uint32_t b = 0; b < n.nj; ++b)
            for (uint32_t a = 0; a < n.ni; ++a) {
                const glm::dvec2 q =
                    b + 1 == n.nj
                        ? outer[a]
                        : inner[a] + (outer[a] - inner[a]) *
                                         (static_cast<double>(b) / static_cast<double>(n.nj - 1));
                m.addVertex({c.x + q.x, c.y + q.y, lerpIndex(p.lo.z, p.hi.z, k, n.nk)});
            }
    auto id = [&](uint32_t a, uint32_t b, uint32_t k) {
        return static_cast<uint32_t>(a % n.ni + size_t{n.ni} * (b + size_t{n.nj} * k));
    };
    for (uint32_t k = 0; k + 1 < n.nk; ++k)
        for (uint32_t b = 0; b + 1 < n.nj; ++b)
            for (uint32_t a = 0; a < n.ni; ++a) appendHex(m, p.split, a, b, k, id);
    return m;
}

}  // namespace

TetMesh makeHoledGrid(const HoledGridParams& p) {
    if (!(p.lo.x < p.hi.x && p.lo.y < p.hi.y && p.lo.z < p.hi.z))
        throw InputError("holed_grid: bounds need min < max on every axis");
    if (!(p.holeSize > 0.0 && p.holeSize < 1.0))
        throw InputError(
            fmt::format("holed_grid: hole_size must be in (0, 1), got {}", p.holeSize));
    if (p.n.ni < 2 || p.n.nj < 2 || p.n.nk < 2)
        throw InputError("holed_grid: needs at least 2 points per axis");
    if (p.split != 5 && p.split != 6)
        throw InputError(fmt::format("holed_grid: split must be 5 or 6, got {}", p.split));
    return p.hole == HoledGridParams::Hole::Box ? boxHoleGrid(p) : cylinderHoleGrid(p);
}

}  // namespace tetrast::tetra
