#include "tetra/vicp/vicp_data.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <mutex>

#include "core/error.h"
#include "core/parallel.h"

namespace tetrast::tetra {

VicpLayout parseVicpLayout(std::string_view s) {
    if (s == "float") return VicpLayout::Float;
    if (s == "short") return VicpLayout::Short;
    throw InputError(fmt::format("vicp vertex layout '{}': expected float | short", s));
}

size_t VicpVertexData::bytesPerTet() const {
    // Float: 15 binary32 per vertex. Short: 4 binary32 (position, plane constant) + 11 int16.
    return size_t(kVicpVerticesPerTet) * (layout == VicpLayout::Float ? 15 * 4 : 4 * 4 + 11 * 2);
}

namespace {

constexpr double kShortMax = 32767.0;

struct TetGeometry {
    std::array<glm::dvec3, 4> n;  // unit outward normal of face f_j (opposite v_j)
    std::array<double, 4> a;      // plane constants n_j·x = a_j
    glm::dvec3 g{0.0};            // scalar gradient
    double q = 0.0;               // longest edge
};

TetGeometry tetGeometry(const TetMesh& mesh, size_t t) {
    const Tet& v = mesh.tets[t];
    std::array<glm::dvec3, 4> p;
    std::array<double, 4> s;
    const auto sc = mesh.scalar();
    for (size_t k = 0; k < 4; ++k) {
        p[k] = mesh.position(v[k]);
        s[k] = sc[v[k]];
    }
    TetGeometry G;
    for (size_t j = 0; j < 4; ++j) {
        const auto& f = kTetFace[j];
        const glm::dvec3 a = p[size_t(f[0])], b = p[size_t(f[1])], c = p[size_t(f[2])];
        glm::dvec3 n = glm::cross(b - a, c - a);
        const double len = glm::length(n);
        n = len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
        G.n[j] = n;
        G.a[j] = glm::dot(n, a);
    }
    // Gradient: (p_i − p_0)·g = s_i − s_0, i = 1..3.
    glm::dmat3 m;  // rows p_i − p_0 (glm is column-major: m[col][row])
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) m[c][i] = p[size_t(i + 1)][c] - p[0][c];
    const double det = glm::determinant(m);
    if (det != 0.0) {
        const glm::dvec3 ds(s[1] - s[0], s[2] - s[0], s[3] - s[0]);
        G.g = glm::inverse(m) * ds;
    }
    for (size_t i = 0; i < 4; ++i)
        for (size_t k = i + 1; k < 4; ++k) G.q = std::max(G.q, glm::length(p[i] - p[k]));
    return G;
}

float shortCode(double x) {  // round half away from zero, saturated to int16
    return static_cast<float>(std::clamp(std::round(x), -kShortMax, kShortMax));
}

}  // namespace

VicpVertexData buildVicpVertexData(const TetMesh& mesh, VicpLayout layout) {
    TETRAST_CHECK(mesh.hasScalar());
    const size_t nt = mesh.tetCount();
    const auto sc = mesh.scalar();
    VicpVertexData d;
    d.layout = layout;
    d.tetCount = nt;
    const size_t nv = nt * kVicpVerticesPerTet;
    d.pos.resize(nv * 4);
    d.tex.resize(nv * 4);
    d.col.resize(nv * 4);
    d.nrm.resize(nv * 3);
    const bool shorts = layout == VicpLayout::Short;
    double qMax = 0.0, gMax = 0.0, sMin = sc.empty() ? 0.0 : sc[0], sMax = sMin;
    for (double v : sc) {
        sMin = std::min(sMin, v);
        sMax = std::max(sMax, v);
    }
    if (shorts) {
        // Ranges of the quantised quantities (a first pass; the geometry is recomputed below).
        std::vector<double> q(nt), g(nt);
        parallelFor(nt, 4096, [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t) {
                const TetGeometry G = tetGeometry(mesh, t);
                q[t] = G.q;
                g[t] = std::max({std::abs(G.g.x), std::abs(G.g.y), std::abs(G.g.z)});
            }
        });
        for (size_t t = 0; t < nt; ++t) {
            qMax = std::max(qMax, q[t]);
            gMax = std::max(gMax, g[t]);
        }
        if (!(qMax > 0.0)) qMax = 1.0;
        if (!(gMax > 0.0)) gMax = 1.0;
        const double sRange = sMax > sMin ? sMax - sMin : 1.0;
        d.normalScale = 1.0 / kShortMax;
        d.edgeScale = qMax / kShortMax;
        d.gradientScale = gMax / kShortMax;
        d.scalarScale = sRange / kShortMax;
        d.scalarOffset = sMin;
    }
    parallelFor(nt, 2048, [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) {
            const TetGeometry G = tetGeometry(mesh, t);
            const Tet& tv = mesh.tets[t];
            for (size_t j = 0; j < 4; ++j) {
                const auto& f = kTetFace[j];
                for (size_t k = 0; k < 3; ++k) {
                    const size_t a = size_t(f[k]);            // this vertex
                    const size_t c = size_t(f[(k + 2) % 3]);  // its edge k→k+1 borders face f_c
                    const size_t i = t * kVicpVerticesPerTet + j * 3 + k;
                    glm::dvec3 n = G.n[a];
                    double pa = G.a[a];
                    if (n.z < 0.0) {  // eq. 4 rebuilds a non-negative third component
                        n = -n;
                        pa = -pa;
                    }
                    const glm::dvec3 p = mesh.position(tv[a]);
                    float* P = &d.pos[i * 4];
                    P[0] = static_cast<float>(p.x);
                    P[1] = static_cast<float>(p.y);
                    P[2] = static_cast<float>(p.z);
                    P[3] = static_cast<float>(pa);
                    float* T = &d.tex[i * 4];
                    float* C = &d.col[i * 4];
                    float* N = &d.nrm[i * 3];
                    T[2] = static_cast<float>(k);
                    const double s = sc[tv[a]];
                    if (shorts) {
                        T[0] = shortCode(n.x * kShortMax);
                        T[1] = shortCode(n.y * kShortMax);
                        T[3] =
                            static_cast<float>(std::min(kShortMax, std::ceil(G.q / d.edgeScale)));
                        for (int m = 0; m < 3; ++m) C[m] = shortCode(G.g[m] / d.gradientScale);
                        C[3] = shortCode((s - d.scalarOffset) / d.scalarScale);
                        for (int m = 0; m < 3; ++m) N[m] = shortCode(G.n[c][m] * kShortMax);
                    } else {
                        T[0] = static_cast<float>(n.x);
                        T[1] = static_cast<float>(n.y);
                        T[3] = static_cast<float>(G.q);
                        for (int m = 0; m < 3; ++m) C[m] = static_cast<float>(G.g[m]);
                        C[3] = static_cast<float>(s);
                        for (int m = 0; m < 3; ++m) N[m] = static_cast<float>(G.n[c][m]);
                    }
                }
            }
        }
    });
    return d;
}

namespace {

uint64_t mix(uint64_t h, const void* data, size_t n) {  // FNV-1a, 64 bit
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

uint64_t meshHash(const TetMesh& mesh) {
    uint64_t h = 14695981039346656037ull;
    h = mix(h, mesh.x.data(), mesh.x.size() * sizeof(double));
    h = mix(h, mesh.y.data(), mesh.y.size() * sizeof(double));
    h = mix(h, mesh.z.data(), mesh.z.size() * sizeof(double));
    h = mix(h, mesh.tets.data(), mesh.tets.size() * sizeof(Tet));
    const auto s = mesh.scalar();
    h = mix(h, s.data(), s.size() * sizeof(double));
    return h;
}

}  // namespace

std::shared_ptr<const VicpVertexData> cachedVicpVertexData(VicpDataCache& cache,
                                                           const TetMesh& mesh, VicpLayout layout) {
    const VicpDataKey key{meshHash(mesh), mesh.tetCount(), mesh.vertexCount(), layout};
    return cache.getOrBuild(key, [&] { return buildVicpVertexData(mesh, layout); });
}

}  // namespace tetrast::tetra
