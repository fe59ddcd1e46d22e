// Test meshes and cameras for the sort tests: jittered convex grids, grids with a slot cut
// out (non-convex), and a twisted ring whose slanted interfaces form a visibility cycle
// when seen along its axis (the seed's slanted-teeth gear, §4, reduced to one ring).
#pragma once

#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/tet_mesh.h"
#include "tetra/mesh/structured.h"

namespace tetrast::sort::test {

// splitmix64: a fixed, platform-independent generator (seeds are printed by the tests).
struct Rng {
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed) {}
    uint64_t next() {
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
};

// A grid of n³ points over [−1, 1]³ with interior points moved by up to `jitter` cell
// widths per axis (boundary points stay, so the mesh stays convex). `folded` (optional)
// counts tets the jitter turned inside out (the mesh is then tangled, not a valid input).
inline TetMesh jitteredGrid(uint32_t n, int split, double jitter, uint64_t seed,
                            size_t* folded = nullptr) {
    TetMesh m = tetra::makeGrid({n, n, n}, {-1, -1, -1}, {1, 1, 1}, split);
    Rng rng(seed);
    const double h = 2.0 / (n - 1);
    for (uint32_t k = 1; k + 1 < n; ++k)
        for (uint32_t j = 1; j + 1 < n; ++j)
            for (uint32_t i = 1; i + 1 < n; ++i) {
                const size_t p = i + size_t{n} * (j + size_t{n} * k);
                m.x[p] += rng.uniform(-jitter, jitter) * h;
                m.y[p] += rng.uniform(-jitter, jitter) * h;
                m.z[p] += rng.uniform(-jitter, jitter) * h;
            }
    // makeGrid orients every tet positively; a sign change means a fold.
    size_t flips = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) flips += m.signedVolume(t) <= 0 ? 1u : 0u;
    if (folded) *folded = flips;
    return m;
}

// Keeps the tets for which keep(centroid) holds (vertices are not compacted).
template <typename Keep>
TetMesh filterTets(const TetMesh& in, Keep keep) {
    TetMesh m = in;
    m.tets.clear();
    for (const Tet& t : in.tets) {
        const glm::dvec3 c =
            (in.position(t[0]) + in.position(t[1]) + in.position(t[2]) + in.position(t[3])) * 0.25;
        if (keep(c)) m.tets.push_back(t);
    }
    return m;
}

// A "U": the grid over [−1, 1]³ with the slot |x| < 0.5, y > −0.5 removed.
inline TetMesh slottedGrid(uint32_t n, int split) {
    TetMesh g = tetra::makeGrid({n, n, n}, {-1, -1, -1}, {1, 1, 1}, split);
    return filterTets(g, [](const glm::dvec3& c) { return !(std::abs(c.x) < 0.5 && c.y > -0.5); });
}

// A ring of `segments` hexahedra (split 5) around the z axis, r in [1, 2], z in [0, h]; the
// interface between neighbours turns by `twist` radians from z = 0 to z = h, so looking
// down the axis every cell is partly in front of the next: a cycle around the ring.
// `folded` (optional) counts tets the twist turned inside out (then the mesh is tangled).
inline TetMesh twistedRing(uint32_t segments, double twist, double h = 0.5,
                           size_t* folded = nullptr) {
    const double pi = 3.14159265358979323846;
    auto ring = [&](double tw) {
        TetMesh m;
        // Points (radial i, angular j, height k), p = i + 2 (j + segments k).
        for (uint32_t k = 0; k < 2; ++k)
            for (uint32_t j = 0; j < segments; ++j)
                for (uint32_t i = 0; i < 2; ++i) {
                    const double a = 2.0 * pi * j / segments + (k ? tw : 0.0);
                    const double r = i ? 2.0 : 1.0;
                    m.addVertex({r * std::cos(a), r * std::sin(a), k ? h : 0.0});
                }
        auto id = [&](uint32_t i, uint32_t j, uint32_t k) {
            return i + 2 * ((j % segments) + segments * k);
        };
        for (uint32_t j = 0; j < segments; ++j) {
            const std::array<uint32_t, 8> c = {id(0, j, 0),     id(1, j, 0),    id(0, j + 1, 0),
                                               id(1, j + 1, 0), id(0, j, 1),    id(1, j, 1),
                                               id(0, j + 1, 1), id(1, j + 1, 1)};
            for (Tet t : tetra::splitHexahedron(c, 5, (j & 1u) != 0)) m.tets.push_back(t);
        }
        return m;
    };
    // Orientation from the untwisted ring; a tet whose volume changes sign was folded.
    const TetMesh flat = ring(0.0);
    TetMesh m = ring(twist);
    size_t flips = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) {
        if (flat.signedVolume(t) < 0) std::swap(m.tets[t][2], m.tets[t][3]);
        if (m.signedVolume(t) <= 0) ++flips;
    }
    if (folded) *folded = flips;
    return m;
}

// A random camera looking at the origin region from distance `dist`.
inline Camera randomCamera(Rng& rng, Projection proj, double dist = 4.0, int size = 64) {
    Camera c;
    c.projection = proj;
    glm::dvec3 d;
    do {
        d = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    } while (glm::length(d) < 0.2 || glm::length(d) > 1.0);
    c.eye = glm::normalize(d) * dist;
    c.target = {rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)};
    c.up = std::abs(d.y) > 0.9 * glm::length(d) ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    c.fovYDeg = 40.0;
    c.orthoHeight = 3.6;
    c.zNear = 0.01;
    c.zFar = 100.0;
    c.width = c.height = size;
    return c;
}

}  // namespace tetrast::sort::test
