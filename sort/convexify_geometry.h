// Internal to sort/: the polygon and convex-polyhedron helpers shared by the convexification
// stages (sort/convexify.cpp: the BSP of the container; sort/convexify_exterior.cpp: the
// seed's exterior-only cutting of the sub-volumes). Not a public API.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <utility>
#include <vector>

namespace tetrast::sort::cvx {

using Poly = std::vector<glm::dvec3>;

struct Plane {
    glm::dvec3 n;  // unit
    double d;
    double dist(const glm::dvec3& p) const { return glm::dot(n, p) - d; }
};

struct BoundaryTri {
    glm::dvec3 v[3];  // outward (counter-clockwise seen from outside)
    Plane plane;      // outward unit normal
    uint32_t tet;
    int face;
    std::array<uint32_t, 3> id;  // mesh vertex ids of v
    bool concavity = false;      // a neighbour bends behind the plane (seed §6.2)
};

struct Fragment {
    Poly v;
    uint32_t tri;
};

struct RegionFace {
    Poly v;
    int32_t plane;  // index into the plane table (container planes and cuts)
    bool flip;      // outward normal of the region face is −n (true) or +n (false)
};

struct Region {
    std::vector<RegionFace> faces;
    std::vector<Fragment> frags;
};

struct Cut {
    Plane plane;
    // The boundary fragments lying in this cut within its node's region (only they can
    // touch the faces that leaves have on this cut).
    std::vector<Fragment> coplanar;
};

struct SplitMix {
    uint64_t s;
    uint64_t next() {
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
};

// Lexicographic order of points (x, then y, then z).
inline bool lexLess(const glm::dvec3& a, const glm::dvec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
}

// Whether a polygon has a vertex more than eps above / below the plane.
inline void sides(const Poly& p, const Plane& pl, double eps, bool& above, bool& below) {
    above = below = false;
    for (const glm::dvec3& v : p) {
        const double d = pl.dist(v);
        above |= d > eps;
        below |= d < -eps;
    }
}

inline double polyArea(const Poly& p) {
    if (p.size() < 3) return 0.0;
    glm::dvec3 a(0.0);
    for (size_t i = 1; i + 1 < p.size(); ++i) a += glm::cross(p[i] - p[0], p[i + 1] - p[0]);
    return 0.5 * glm::length(a);
}

// Splits a convex polygon by the plane; vertices within eps count as on it. Points on the
// plane (vertices and edge crossings) are appended to `onPlane`.
inline void splitPoly(const Poly& in, const Plane& pl, double eps, Poly& pos, Poly& neg,
                      Poly* onPlane) {
    pos.clear();
    neg.clear();
    const size_t n = in.size();
    std::vector<double> s(n);
    for (size_t i = 0; i < n; ++i) {
        s[i] = pl.dist(in[i]);
        if (std::abs(s[i]) <= eps) s[i] = 0.0;
    }
    for (size_t i = 0; i < n; ++i) {
        const size_t j = (i + 1) % n;
        const glm::dvec3& a = in[i];
        if (s[i] >= 0) pos.push_back(a);
        if (s[i] <= 0) neg.push_back(a);
        if (s[i] == 0 && onPlane) onPlane->push_back(a);
        if ((s[i] > 0 && s[j] < 0) || (s[i] < 0 && s[j] > 0)) {
            const double t = s[i] / (s[i] - s[j]);
            const glm::dvec3 x = a + (in[j] - a) * t;
            pos.push_back(x);
            neg.push_back(x);
            if (onPlane) onPlane->push_back(x);
        }
    }
}

// An orthonormal basis (u, w) of the plane with normal n.
inline void planeBasis(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& w) {
    const glm::dvec3 a = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    u = glm::normalize(glm::cross(n, a));
    w = glm::cross(n, u);
}

// Convex hull (counter-clockwise about n) of points lying on a plane; near-duplicates merge.
inline Poly hullOnPlane(const Poly& pts, const glm::dvec3& n, double eps) {
    if (pts.size() < 3) return {};
    glm::dvec3 u, w;
    planeBasis(n, u, w);
    std::vector<std::pair<glm::dvec2, size_t>> p(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) p[i] = {{glm::dot(pts[i], u), glm::dot(pts[i], w)}, i};
    std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
        return a.first.x < b.first.x || (a.first.x == b.first.x && a.first.y < b.first.y);
    });
    auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<std::pair<glm::dvec2, size_t>> h(2 * p.size());
    size_t k = 0;
    const double tol = eps * eps;
    for (size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross(h[k - 2].first, h[k - 1].first, p[i].first) <= tol) --k;
        h[k++] = p[i];
    }
    for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(h[k - 2].first, h[k - 1].first, p[i].first) <= tol) --k;
        h[k++] = p[i];
    }
    h.resize(k > 0 ? k - 1 : 0);
    Poly out;
    for (const auto& e : h) {
        if (!out.empty() && glm::length(pts[e.second] - out.back()) <= eps) continue;
        out.push_back(pts[e.second]);
    }
    while (out.size() > 1 && glm::length(out.front() - out.back()) <= eps) out.pop_back();
    if (out.size() < 3) return {};
    return out;
}

// The intersection of two convex polygons lying (nearly) in the plane n·x = d, clipped in
// 2D (Sutherland–Hodgman) and lifted back onto the plane; empty when they do not overlap.
inline Poly overlapPoly(const Poly& a, const Poly& b, const glm::dvec3& n, double d) {
    glm::dvec3 u, w;
    planeBasis(n, u, w);
    auto proj = [&](const Poly& p) {
        std::vector<glm::dvec2> q(p.size());
        for (size_t i = 0; i < p.size(); ++i) q[i] = {glm::dot(p[i], u), glm::dot(p[i], w)};
        // Counter-clockwise.
        double area = 0;
        for (size_t i = 0; i < q.size(); ++i) {
            const glm::dvec2& s = q[i];
            const glm::dvec2& t = q[(i + 1) % q.size()];
            area += s.x * t.y - s.y * t.x;
        }
        if (area < 0) std::reverse(q.begin(), q.end());
        return q;
    };
    std::vector<glm::dvec2> subject = proj(a);
    const std::vector<glm::dvec2> clip = proj(b);
    // Bounding-box rejection.
    glm::dvec2 alo(1e300), ahi(-1e300), blo(1e300), bhi(-1e300);
    for (const auto& p : subject) alo = glm::min(alo, p), ahi = glm::max(ahi, p);
    for (const auto& p : clip) blo = glm::min(blo, p), bhi = glm::max(bhi, p);
    if (alo.x >= bhi.x || blo.x >= ahi.x || alo.y >= bhi.y || blo.y >= ahi.y) return {};
    std::vector<glm::dvec2> next;
    for (size_t i = 0; i < clip.size() && !subject.empty(); ++i) {
        const glm::dvec2 e0 = clip[i], e1 = clip[(i + 1) % clip.size()];
        auto side = [&](const glm::dvec2& p) {
            return (e1.x - e0.x) * (p.y - e0.y) - (e1.y - e0.y) * (p.x - e0.x);
        };
        next.clear();
        for (size_t j = 0; j < subject.size(); ++j) {
            const glm::dvec2 p = subject[j], q = subject[(j + 1) % subject.size()];
            const double sp = side(p), sq = side(q);
            if (sp >= 0) next.push_back(p);
            if ((sp >= 0) != (sq >= 0)) next.push_back(p + (q - p) * (sp / (sp - sq)));
        }
        subject.swap(next);
    }
    if (subject.size() < 3) return {};
    Poly out(subject.size());
    for (size_t i = 0; i < subject.size(); ++i)
        out[i] = u * subject[i].x + w * subject[i].y + n * d;
    return out;
}

// Area of the intersection of two convex polygons lying (nearly) in the plane with normal n.
inline double overlapArea(const Poly& a, const Poly& b, const glm::dvec3& n) {
    return polyArea(overlapPoly(a, b, n, 0.0));
}

// Splits the convex polyhedron `faces` by the plane of cut `cutId`: `pos` / `neg` get the
// face pieces on either side and the cap polygon where the plane meets it (the positive
// side's cap faces −n, the negative side's +n). Pieces of no more than areaEps vanish.
inline void splitConvex(const std::vector<RegionFace>& faces, const Plane& pl, int32_t cutId,
                        double eps, double areaEps, std::vector<RegionFace>& pos,
                        std::vector<RegionFace>& neg) {
    Poly pa, pb, onPlane;
    for (const RegionFace& f : faces) {
        splitPoly(f.v, pl, eps, pa, pb, &onPlane);
        if (pa.size() >= 3 && polyArea(pa) > areaEps) pos.push_back({pa, f.plane, f.flip});
        if (pb.size() >= 3 && polyArea(pb) > areaEps) neg.push_back({pb, f.plane, f.flip});
    }
    Poly cap = hullOnPlane(onPlane, pl.n, eps);
    if (!cap.empty()) {
        pos.push_back({cap, cutId, true});  // positive side: outward is −n
        neg.push_back({std::move(cap), cutId, false});
    }
}

// Volume of a closed convex polyhedron given by its face polygons.
inline double convexVolume(const std::vector<RegionFace>& faces) {
    glm::dvec3 c(0.0);
    size_t nv = 0;
    for (const RegionFace& f : faces)
        for (const glm::dvec3& v : f.v) c += v, ++nv;
    if (nv == 0) return 0.0;
    c /= static_cast<double>(nv);
    double vol = 0;
    for (const RegionFace& f : faces)
        for (size_t i = 1; i + 1 < f.v.size(); ++i)
            vol += std::abs(glm::dot(f.v[0] - c, glm::cross(f.v[i] - c, f.v[i + 1] - c))) / 6.0;
    return vol;
}

// Merging of convex unions: neighbouring cells whose union is convex are merged, largest
// contact first. The union of convex A and B on the two sides of their contact plane Q is
// convex exactly when every vertex of B lies inside every face plane of A other than Q,
// and the other way round (then the union equals the intersection of those half-spaces).
struct MergeCell {
    std::vector<glm::dvec3> verts;  // extreme points
    std::vector<Plane> planes;      // outward face planes
    glm::dvec3 weighted{0.0};       // Σ volume · centroid of the members
    double volume = 0;
};
struct MergeLink {
    uint32_t a, b;  // cells on the negative / positive side of the cut
    int32_t cut;
    double area;
};
// `root` is a union-find forest over the cells (root[x] == x initially); a merged pair
// keeps the lower index as representative, whose MergeCell then describes the union.
// Returns the number of merges.
inline size_t mergeConvexUnions(std::vector<MergeCell>& cell, const std::vector<MergeLink>& links,
                                const std::vector<Cut>& cuts, double mergeTol,
                                std::vector<uint32_t>& root) {
    auto find = [&](uint32_t x) {
        while (root[x] != x) x = root[x] = root[root[x]];
        return x;
    };
    auto coplanar = [&](const Plane& p, const Plane& q) {
        return std::abs(std::abs(glm::dot(p.n, q.n)) - 1.0) <= 1e-9 &&
               std::abs(p.dist(q.n * q.d)) <= mergeTol;
    };
    auto inside = [&](const MergeCell& a, const MergeCell& b, const Plane& q) {
        for (const Plane& p : a.planes) {
            if (coplanar(p, q)) continue;
            for (const glm::dvec3& v : b.verts)
                if (p.dist(v) > mergeTol) return false;
        }
        return true;
    };
    size_t merges = 0;
    std::vector<uint32_t> byArea(links.size());
    for (uint32_t i = 0; i < byArea.size(); ++i) byArea[i] = i;
    std::stable_sort(byArea.begin(), byArea.end(),
                     [&](uint32_t a, uint32_t b) { return links[a].area > links[b].area; });
    for (uint32_t li : byArea) {
        const MergeLink& ll = links[li];
        uint32_t a = find(ll.a), b = find(ll.b);
        if (a == b) continue;
        const Plane& q = cuts[static_cast<size_t>(ll.cut)].plane;
        if (!inside(cell[a], cell[b], q) || !inside(cell[b], cell[a], q)) continue;
        if (b < a) std::swap(a, b);
        MergeCell& m = cell[a];
        MergeCell& o = cell[b];
        std::vector<Plane> planes;
        for (const MergeCell* src : {&m, &o})
            for (const Plane& p : src->planes) {
                if (coplanar(p, q)) continue;
                bool dup = false;
                for (const Plane& e : planes)
                    dup = dup ||
                          (glm::dot(e.n, p.n) > 1.0 - 1e-12 && std::abs(e.d - p.d) <= mergeTol);
                if (!dup) planes.push_back(p);
            }
        // Keep the extreme points: those on at least three of the face planes.
        std::vector<glm::dvec3> verts;
        for (const MergeCell* src : {&m, &o})
            for (const glm::dvec3& v : src->verts) {
                int on = 0;
                for (const Plane& p : planes) on += std::abs(p.dist(v)) <= mergeTol ? 1 : 0;
                if (on < 3) continue;
                bool dup = false;
                for (const glm::dvec3& e : verts) dup = dup || glm::length(e - v) <= mergeTol;
                if (!dup) verts.push_back(v);
            }
        m.planes = std::move(planes);
        m.verts = std::move(verts);
        m.weighted += o.weighted;
        m.volume += o.volume;
        o = MergeCell{};
        root[b] = a;
        ++merges;
    }
    return merges;
}

// The seed's exterior-only cutting (sort/convexify_exterior.cpp). The exterior volume is
// held as convex atoms (the exterior leaves of the container's BSP) with explicit contact
// polygons: atom–tet (a boundary triangle) and atom–atom. A sub-volume is a connected set
// of atoms; cutting it by a plane splits only its own atoms.
struct Atom {
    std::vector<RegionFace> faces;
};
struct TetContact {
    uint32_t atom, tri;
    Poly poly;  // empty: dead
};
struct AtomContact {
    uint32_t neg, pos;  // atoms on the negative / positive side of the contact plane
    int32_t plane;      // index into the cut table
    Poly poly;          // empty: dead
};
struct ExteriorParams {
    double eps = 0, areaEps = 0;
    int candidates = 10;
    bool concavityCuts = true;
};
struct ExteriorResult {
    std::vector<uint32_t> cellOf;  // per atom: its final convex sub-volume
    size_t cells = 0;              // final sub-volumes (the auxiliary cells)
    size_t cuts = 0;               // planes applied to a sub-volume
    size_t separations = 0;        // sub-volumes split off for free (disconnected parts)
    size_t atomsAfter = 0;         // atoms after the cuts
    size_t rejected = 0;           // candidate planes that could not split their sub-volume
};
// Cuts until every sub-volume is convex and connected (seed §6.1), choosing planes as
// §6.2 (sort/convexify.h). `atoms`, the contact lists and `cuts` grow as atoms are split.
ExteriorResult cutExterior(std::vector<Atom>& atoms, std::vector<TetContact>& tetContacts,
                           std::vector<AtomContact>& atomContacts, std::vector<Cut>& cuts,
                           const std::vector<BoundaryTri>& tris, const ExteriorParams& params,
                           SplitMix& rng);

}  // namespace tetrast::sort::cvx
