// Convexification (seed paper §6) as a binary space partition of the convex container by
// planes through boundary triangles; see sort/convexify.h for the method. Vertices within
// eps of a cutting plane count as on it (§6: "vertices with a very small distance to P are
// moved onto the cutting plane"), so near-coplanar boundary triangles are not shredded.
//
// Differences from the seed's formulation (documented in bench/RESULTS.md): the partition
// cuts the whole container, not only the exterior sub-volume, and a disconnected exterior
// region is split by planes rather than separated for free; the merge pass undoes the cuts
// whose two sides form one convex exterior cell, but the count stays above the seed's.
#include "sort/convexify.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <numeric>

#include "core/error.h"

namespace tetrast::sort {

namespace {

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

double polyArea(const Poly& p) {
    if (p.size() < 3) return 0.0;
    glm::dvec3 a(0.0);
    for (size_t i = 1; i + 1 < p.size(); ++i) a += glm::cross(p[i] - p[0], p[i + 1] - p[0]);
    return 0.5 * glm::length(a);
}

// Splits a convex polygon by the plane; vertices within eps count as on it. Points on the
// plane (vertices and edge crossings) are appended to `onPlane`.
void splitPoly(const Poly& in, const Plane& pl, double eps, Poly& pos, Poly& neg, Poly* onPlane) {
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
void planeBasis(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& w) {
    const glm::dvec3 a = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    u = glm::normalize(glm::cross(n, a));
    w = glm::cross(n, u);
}

// Convex hull (counter-clockwise about n) of points lying on a plane; near-duplicates merge.
Poly hullOnPlane(const Poly& pts, const glm::dvec3& n, double eps) {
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

// Area of the intersection of two convex polygons lying (nearly) in the plane with normal n.
double overlapArea(const Poly& a, const Poly& b, const glm::dvec3& n) {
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
    if (alo.x >= bhi.x || blo.x >= ahi.x || alo.y >= bhi.y || blo.y >= ahi.y) return 0.0;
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
    double area = 0;
    for (size_t i = 0; i < subject.size(); ++i) {
        const glm::dvec2& s = subject[i];
        const glm::dvec2& t = subject[(i + 1) % subject.size()];
        area += s.x * t.y - s.y * t.x;
    }
    return 0.5 * std::abs(area);
}

// Volume of a closed convex polyhedron given by its face polygons.
double convexVolume(const std::vector<RegionFace>& faces) {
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

// Generalised winding number of the closed boundary around p (≈1 inside, ≈0 outside).
double windingNumber(const std::vector<BoundaryTri>& tris, const glm::dvec3& p) {
    double sum = 0;
    for (const BoundaryTri& t : tris) {
        const glm::dvec3 a = t.v[0] - p, b = t.v[1] - p, c = t.v[2] - p;
        const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
        const double num = glm::dot(a, glm::cross(b, c));
        const double den =
            la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
        sum += 2.0 * std::atan2(num, den);
    }
    return sum / (4.0 * 3.14159265358979323846);
}

}  // namespace

ConvexifyResult convexify(const TetMesh& mesh, const MeshTopology& topo, const SortOptions& options,
                          CellGraph& g) {
    ConvexifyResult r;
    r.boundaryTriangles = topo.boundary.size();
    if (topo.convex) {
        // S0 is empty (seed §6.1): nothing to add.
        r.alreadyConvex = true;
        return r;
    }
    const Bounds3 bb = mesh.bounds();
    const double diag = glm::length(bb.extent());
    if (!(diag > 0.0)) throw InputError("convexify: the mesh has an empty bounding box");
    const double eps = options.snapRelative * diag;  // snap distance to a cutting plane
    const double areaEps = 1e-12 * diag * diag;      // fragments smaller than this vanish

    // Boundary triangles, oriented outward by the opposite vertex.
    std::vector<BoundaryTri> tris;
    tris.reserve(topo.boundary.size());
    for (const BoundaryFace& bf : topo.boundary) {
        const Tet& tv = mesh.tets[bf.tet];
        const auto& lf = kTetFace[bf.face];
        BoundaryTri t;
        for (int i = 0; i < 3; ++i)
            t.v[i] = mesh.position(tv[static_cast<size_t>(lf[static_cast<size_t>(i)])]);
        glm::dvec3 n = glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]);
        if (glm::dot(n, mesh.position(tv[bf.face]) - t.v[0]) > 0.0) {
            std::swap(t.v[1], t.v[2]);
            n = -n;
        }
        const double len = glm::length(n);
        if (!(len > 0.0)) continue;  // degenerate face: no plane, no relation
        t.plane = {n / len, glm::dot(n / len, t.v[0])};
        t.tet = bf.tet;
        t.face = bf.face;
        for (size_t i = 0; i < 3; ++i) {
            const glm::dvec3 p = t.v[i];
            for (size_t k = 0; k < 3; ++k) {
                const uint32_t vid = tv[static_cast<size_t>(lf[k])];
                if (mesh.position(vid) == p) t.id[i] = vid;
            }
        }
        tris.push_back(t);
    }
    // Seed §6.2: a cut through T removes a concavity of the exterior when T has a
    // neighbour across an edge with an opening angle below 180° there, i.e. the neighbour's
    // far vertex lies behind T's plane (a convex edge of the mesh).
    {
        std::vector<std::pair<std::pair<uint32_t, uint32_t>, uint32_t>> edges;
        for (uint32_t i = 0; i < tris.size(); ++i)
            for (size_t e = 0; e < 3; ++e) {
                const uint32_t a = tris[i].id[e], b = tris[i].id[(e + 1) % 3];
                edges.push_back({{std::min(a, b), std::max(a, b)}, i});
            }
        std::sort(edges.begin(), edges.end());
        for (size_t i = 0; i < edges.size();) {
            size_t j = i;
            while (j < edges.size() && edges[j].first == edges[i].first) ++j;
            for (size_t x = i; x < j; ++x)
                for (size_t y = i; y < j; ++y) {
                    if (x == y) continue;
                    BoundaryTri& t = tris[edges[x].second];
                    const BoundaryTri& o = tris[edges[y].second];
                    for (size_t k = 0; k < 3; ++k)
                        if (o.id[k] != edges[i].first.first && o.id[k] != edges[i].first.second &&
                            t.plane.dist(o.v[k]) < -eps)
                            t.concavity = true;
                }
            i = j;
        }
    }

    // The root region: the bounding box (faces outward), with every boundary triangle that
    // does not lie on a box face as a fragment.
    std::vector<Region> work(1);
    std::vector<Cut> cuts;  // every plane a region face lies on: container planes, then cuts
    {
        const glm::dvec3 lo = bb.lo, hi = bb.hi;
        auto P = [&](int i, int j, int k) {
            return glm::dvec3(i ? hi.x : lo.x, j ? hi.y : lo.y, k ? hi.z : lo.z);
        };
        Region& root = work[0];
        // Box faces in the order of the container planes below (+x, −x, +y, −y, +z, −z).
        root.faces = {{{P(1, 0, 0), P(1, 1, 0), P(1, 1, 1), P(1, 0, 1)}, 0, false},
                      {{P(0, 0, 0), P(0, 0, 1), P(0, 1, 1), P(0, 1, 0)}, 1, false},
                      {{P(0, 1, 0), P(0, 1, 1), P(1, 1, 1), P(1, 1, 0)}, 2, false},
                      {{P(0, 0, 0), P(1, 0, 0), P(1, 0, 1), P(0, 0, 1)}, 3, false},
                      {{P(0, 0, 1), P(1, 0, 1), P(1, 1, 1), P(0, 1, 1)}, 4, false},
                      {{P(0, 0, 0), P(0, 1, 0), P(1, 1, 0), P(1, 0, 0)}, 5, false}};
        // Container planes: the box, and with the hull container every boundary triangle
        // that supports the mesh (all boundary vertices on or behind its plane). The
        // container is then the box cut by those planes: a convex polyhedron containing
        // the convex hull, equal to it where the hull's facets are boundary triangles.
        std::vector<Plane> container;
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 n(0.0);
            n[axis] = 1.0;
            container.push_back({n, hi[axis]});
            container.push_back({-n, -lo[axis]});
        }
        if (options.container == Container::Hull) {
            std::vector<glm::dvec3> bverts;
            {
                std::vector<uint8_t> seen(mesh.vertexCount(), 0);
                for (const BoundaryFace& bf : topo.boundary)
                    for (uint32_t v : boundaryFaceVertices(mesh, bf))
                        if (!seen[v]) {
                            seen[v] = 1;
                            bverts.push_back(mesh.position(v));
                        }
            }
            const size_t boxPlanes = container.size();
            Poly pa, pb, onPlane;
            for (const BoundaryTri& t : tris) {
                bool known = false;
                for (size_t k = 0; k < container.size() && !known; ++k)
                    known = std::abs(container[k].dist(t.v[0])) <= eps &&
                            std::abs(container[k].dist(t.v[1])) <= eps &&
                            std::abs(container[k].dist(t.v[2])) <= eps;
                if (known) continue;
                bool supporting = true;
                for (const glm::dvec3& v : bverts)
                    if (t.plane.dist(v) > eps) {
                        supporting = false;
                        break;
                    }
                if (!supporting) continue;
                container.push_back(t.plane);
                const int32_t planeId = static_cast<int32_t>(container.size() - 1);
                // Keep the inner side of the container so far, if the plane cuts it at all.
                bool crosses = false;
                for (const RegionFace& f : root.faces)
                    for (const glm::dvec3& v : f.v) crosses |= t.plane.dist(v) > eps;
                if (!crosses) continue;
                std::vector<RegionFace> kept;
                onPlane.clear();
                for (const RegionFace& f : root.faces) {
                    splitPoly(f.v, t.plane, eps, pa, pb, &onPlane);
                    if (pb.size() >= 3 && polyArea(pb) > areaEps)
                        kept.push_back({pb, f.plane, f.flip});
                }
                Poly cap = hullOnPlane(onPlane, t.plane.n, eps);
                if (!cap.empty()) kept.push_back({cap, planeId, false});
                root.faces = std::move(kept);
            }
            r.containerPlanes = container.size() - boxPlanes;
        }
        r.containerVolume = convexVolume(root.faces);
        for (const Plane& c : container) cuts.push_back({c, {}});
        for (uint32_t i = 0; i < tris.size(); ++i) {
            const BoundaryTri& t = tris[i];
            bool onContainer = false;
            for (const Plane& c : container)
                if (std::abs(c.dist(t.v[0])) <= eps && std::abs(c.dist(t.v[1])) <= eps &&
                    std::abs(c.dist(t.v[2])) <= eps) {
                    onContainer = true;
                    break;
                }
            if (!onContainer) root.frags.push_back({{t.v[0], t.v[1], t.v[2]}, i});
        }
    }

    std::vector<std::vector<RegionFace>> leaves;
    SplitMix rng{options.seed};
    const size_t candidates = static_cast<size_t>(options.cutCandidates);
    Poly pa, pb, onPlane;
    std::vector<uint32_t> pool;
    while (!work.empty()) {
        Region reg = std::move(work.back());
        work.pop_back();
        if (reg.frags.empty()) {
            leaves.push_back(std::move(reg.faces));
            continue;
        }
        // §6.2: the candidate whose plane straddles the fewest fragments.
        // Candidates are fragments of triangles at a concavity when there are any.
        pool.clear();
        if (options.concavityCuts)
            for (uint32_t i = 0; i < reg.frags.size(); ++i)
                if (tris[reg.frags[i].tri].concavity) pool.push_back(i);
        if (pool.empty())
            for (uint32_t i = 0; i < reg.frags.size(); ++i) pool.push_back(i);
        size_t best = 0, bestScore = SIZE_MAX;
        for (size_t c = 0; c < candidates; ++c) {
            const size_t pick = pool[static_cast<size_t>(rng.next() % pool.size())];
            const Plane& pl = tris[reg.frags[pick].tri].plane;
            size_t score = 0;
            for (const Fragment& f : reg.frags) {
                bool above = false, below = false;
                for (const glm::dvec3& v : f.v) {
                    const double d = pl.dist(v);
                    above |= d > eps;
                    below |= d < -eps;
                }
                score += above && below ? 1u : 0u;
                if (score >= bestScore) break;
            }
            if (score < bestScore) {
                bestScore = score;
                best = pick;
            }
        }
        const Plane pl = tris[reg.frags[best].tri].plane;
        const int32_t cutId = static_cast<int32_t>(cuts.size());
        cuts.push_back({pl, {}});

        // Does the plane really pass through the region?
        bool anyPos = false, anyNeg = false;
        for (const RegionFace& f : reg.faces)
            for (const glm::dvec3& v : f.v) {
                const double d = pl.dist(v);
                anyPos |= d > eps;
                anyNeg |= d < -eps;
            }

        Region pos, neg;
        for (Fragment& f : reg.frags) {
            bool above = false, below = false;
            for (const glm::dvec3& v : f.v) {
                const double d = pl.dist(v);
                above |= d > eps;
                below |= d < -eps;
            }
            if (!above && !below) {
                cuts.back().coplanar.push_back(std::move(f));
                continue;
            }
            if (!anyPos || !anyNeg) {
                (anyPos ? pos : neg).frags.push_back(std::move(f));
                continue;
            }
            if (!below) {
                pos.frags.push_back(std::move(f));
            } else if (!above) {
                neg.frags.push_back(std::move(f));
            } else {
                splitPoly(f.v, pl, eps, pa, pb, nullptr);
                if (polyArea(pa) > areaEps) pos.frags.push_back({pa, f.tri});
                if (polyArea(pb) > areaEps) neg.frags.push_back({pb, f.tri});
            }
        }
        if (!anyPos || !anyNeg) {
            // The plane only touches the region: it keeps its shape, minus the fragments
            // lying in the plane. They lie on one of the region's faces; they are filed
            // under that face's plane, whose leaf faces they can touch.
            for (Fragment& f : cuts[static_cast<size_t>(cutId)].coplanar) {
                for (const RegionFace& rf : reg.faces) {
                    const Plane& fp = cuts[static_cast<size_t>(rf.plane)].plane;
                    bool on = true;
                    for (const glm::dvec3& v : f.v) on = on && std::abs(fp.dist(v)) <= eps;
                    if (on) {
                        cuts[static_cast<size_t>(rf.plane)].coplanar.push_back(std::move(f));
                        break;
                    }
                }
            }
            cuts[static_cast<size_t>(cutId)].coplanar.clear();
            Region& keep = anyPos ? pos : neg;
            keep.faces = std::move(reg.faces);
            work.push_back(std::move(keep));
            continue;
        }
        onPlane.clear();
        for (const RegionFace& f : reg.faces) {
            splitPoly(f.v, pl, eps, pa, pb, &onPlane);
            if (pa.size() >= 3 && polyArea(pa) > areaEps)
                pos.faces.push_back({pa, f.plane, f.flip});
            if (pb.size() >= 3 && polyArea(pb) > areaEps)
                neg.faces.push_back({pb, f.plane, f.flip});
        }
        Poly cap = hullOnPlane(onPlane, pl.n, eps);
        if (!cap.empty()) {
            pos.faces.push_back({cap, cutId, true});  // positive child: outward is −n
            neg.faces.push_back({cap, cutId, false});
        }
        ++r.cuts;
        // Depth first: the negative side is processed after the positive side.
        work.push_back(std::move(neg));
        work.push_back(std::move(pos));
    }
    r.leaves = leaves.size();

    // Leaf faces by plane: evidence of inside/outside from the boundary triangles they
    // touch, and the leaf–leaf contacts.
    struct FaceRef {
        uint32_t leaf, face;
    };
    std::vector<std::vector<FaceRef>> byCut(cuts.size());
    for (uint32_t l = 0; l < leaves.size(); ++l)
        for (uint32_t f = 0; f < leaves[l].size(); ++f)
            byCut[static_cast<size_t>(leaves[l][f].plane)].push_back({l, f});
    std::vector<int> outsideVotes(leaves.size(), 0), insideVotes(leaves.size(), 0);
    struct TetLink {
        uint32_t leaf, tri;
        double area;
    };
    struct LeafLink {
        uint32_t negLeaf, posLeaf;
        int32_t cut;
        double area;
    };
    std::vector<TetLink> tetLinks;
    std::vector<LeafLink> leafLinks;
    for (size_t c = 0; c < cuts.size(); ++c) {
        const auto& refs = byCut[c];
        if (refs.empty()) continue;
        const glm::dvec3 n = cuts[c].plane.n;
        for (const FaceRef& fr : refs) {
            const RegionFace& face = leaves[fr.leaf][fr.face];
            for (const Fragment& frag : cuts[c].coplanar) {
                const uint32_t ti = frag.tri;
                const BoundaryTri& t = tris[ti];
                const double area = overlapArea(face.v, frag.v, n);
                if (area <= areaEps) continue;
                const glm::dvec3 faceOut = face.flip ? -n : n;
                if (glm::dot(t.plane.n, faceOut) < 0.0) {
                    ++outsideVotes[fr.leaf];
                    tetLinks.push_back({fr.leaf, ti, area});
                } else {
                    ++insideVotes[fr.leaf];
                }
            }
        }
        for (const FaceRef& a : refs) {
            if (leaves[a.leaf][a.face].flip) continue;  // a: negative-side leaf
            for (const FaceRef& b : refs) {
                if (!leaves[b.leaf][b.face].flip) continue;
                const double area =
                    overlapArea(leaves[a.leaf][a.face].v, leaves[b.leaf][b.face].v, n);
                if (area > areaEps)
                    leafLinks.push_back({a.leaf, b.leaf, static_cast<int32_t>(c), area});
            }
        }
    }

    // Classify the leaves.
    std::vector<uint8_t> outside(leaves.size(), 0);
    std::vector<glm::dvec3> leafCentroid(leaves.size());
    std::vector<double> leafVolume(leaves.size(), 0.0);
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        glm::dvec3 c(0.0);
        size_t nv = 0;
        for (const RegionFace& f : leaves[l])
            for (const glm::dvec3& v : f.v) c += v, ++nv;
        c /= static_cast<double>(std::max<size_t>(nv, 1));
        bool out;
        if (outsideVotes[l] > 0 && insideVotes[l] == 0)
            out = true;
        else if (insideVotes[l] > 0 && outsideVotes[l] == 0)
            out = false;
        else
            out = std::abs(windingNumber(tris, c)) < 0.5;
        // Leaf volume: tetrahedra fanned from the interior point (faces are convex).
        double vol = 0;
        for (const RegionFace& f : leaves[l])
            for (size_t i = 1; i + 1 < f.v.size(); ++i)
                vol += std::abs(glm::dot(f.v[0] - c, glm::cross(f.v[i] - c, f.v[i + 1] - c))) / 6.0;
        (out ? r.exteriorVolume : r.interiorVolume) += vol;
        if (outsideVotes[l] > 0 && insideVotes[l] > 0) ++r.conflictingLeaves;
        outside[l] = out ? 1 : 0;
        leafCentroid[l] = c;
        leafVolume[l] = vol;
        if (out) ++r.exteriorLeaves;
    }

    // Merging (the BSP analogue of the seed's rule that a cut must remove a concavity): a
    // plane that splits a region also splits exterior parts that needed no cut, and leaves
    // thin wedges where it grazes the boundary. Neighbouring exterior leaves whose union is
    // convex are merged, largest contact first. The union of convex A and B on the two
    // sides of their contact plane Q is convex exactly when every vertex of B lies inside
    // every face plane of A other than Q, and the other way round (then the union equals
    // the intersection of those half-spaces).
    std::vector<uint32_t> root(leaves.size());
    std::iota(root.begin(), root.end(), 0u);
    auto find = [&](uint32_t x) {
        while (root[x] != x) x = root[x] = root[root[x]];
        return x;
    };
    struct MergeCell {
        std::vector<glm::dvec3> verts;  // extreme points
        std::vector<Plane> planes;      // outward face planes
        glm::dvec3 weighted{0.0};       // Σ volume · centroid of the member leaves
        double volume = 0;
    };
    std::vector<MergeCell> cell(leaves.size());
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        if (!outside[l]) continue;
        MergeCell& m = cell[l];
        for (const RegionFace& f : leaves[l]) {
            const Plane& p = cuts[static_cast<size_t>(f.plane)].plane;
            m.planes.push_back(f.flip ? Plane{-p.n, -p.d} : p);
            for (const glm::dvec3& v : f.v) m.verts.push_back(v);
        }
        m.weighted = leafCentroid[l] * leafVolume[l];
        m.volume = leafVolume[l];
    }
    const double mergeTol = eps;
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
    if (options.mergeAuxCells) {
        std::vector<uint32_t> byArea(leafLinks.size());
        std::iota(byArea.begin(), byArea.end(), 0u);
        std::stable_sort(byArea.begin(), byArea.end(), [&](uint32_t a, uint32_t b) {
            return leafLinks[a].area > leafLinks[b].area;
        });
        for (uint32_t li : byArea) {
            const LeafLink& ll = leafLinks[li];
            if (!outside[ll.negLeaf] || !outside[ll.posLeaf]) continue;
            uint32_t a = find(ll.negLeaf), b = find(ll.posLeaf);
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
            ++r.merges;
        }
    }

    // Aux ids (one per merged cell) follow the tets, in leaf order of the merged cells.
    std::vector<uint32_t> auxId(leaves.size(), kNoTet);
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        if (!outside[l] || find(l) != l) continue;
        auxId[l] = g.cellCount++;
        const MergeCell& m = cell[l];
        g.centroid.push_back(m.volume > 0 ? m.weighted / m.volume : leafCentroid[l]);
        ++r.auxCells;
    }
    for (uint32_t l = 0; l < leaves.size(); ++l)
        if (outside[l]) auxId[l] = auxId[find(l)];
    TETRAST_CHECK_EQ(g.centroid.size(), size_t{g.cellCount});

    // Faces of the merged cells: member faces not lying against another member.
    std::vector<std::vector<uint8_t>> internal(leaves.size());
    for (uint32_t l = 0; l < leaves.size(); ++l) internal[l].assign(leaves[l].size(), 0);
    for (const LeafLink& ll : leafLinks) {
        if (!outside[ll.negLeaf] || !outside[ll.posLeaf]) continue;
        if (auxId[ll.negLeaf] != auxId[ll.posLeaf]) continue;
        for (uint32_t l : {ll.negLeaf, ll.posLeaf})
            for (size_t f = 0; f < leaves[l].size(); ++f)
                if (leaves[l][f].plane == ll.cut) internal[l][f] = 1;
    }
    r.auxCellFaces.assign(r.auxCells, {});
    std::vector<std::vector<std::pair<int32_t, bool>>> facePlanes(r.auxCells);
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        if (!outside[l]) continue;
        const size_t a = auxId[l] - g.tetCount;
        for (size_t f = 0; f < leaves[l].size(); ++f) {
            if (internal[l][f]) continue;
            r.auxCellFaces[a].push_back(leaves[l][f].v);
            facePlanes[a].push_back({leaves[l][f].plane, leaves[l][f].flip});
        }
    }
    size_t auxFacesTotal = 0;
    for (auto& fp : facePlanes) {
        std::sort(fp.begin(), fp.end());
        auxFacesTotal += static_cast<size_t>(std::unique(fp.begin(), fp.end()) - fp.begin());
    }

    // Graph faces, each contact once.
    // Contacts smaller than minContactRelative · diag² are dropped (see SortOptions).
    const double minContact = options.minContactRelative * diag * diag;
    std::vector<std::pair<std::pair<uint32_t, uint32_t>, double>> tetContacts;  // (tri, aux)
    for (const TetLink& tl : tetLinks)
        if (auxId[tl.leaf] != kNoTet) tetContacts.push_back({{tl.tri, auxId[tl.leaf]}, tl.area});
    std::sort(tetContacts.begin(), tetContacts.end());
    for (size_t i = 0; i < tetContacts.size();) {
        size_t j = i;
        double area = 0;
        for (; j < tetContacts.size() && tetContacts[j].first == tetContacts[i].first; ++j)
            area += tetContacts[j].second;
        const auto [tri, aux] = tetContacts[i].first;
        i = j;
        if (area < minContact) {
            ++r.droppedContacts;
            continue;
        }
        const BoundaryTri& t = tris[tri];
        const glm::dvec4 p = outwardFacePlane(mesh, t.tet, t.face);
        g.addFace(t.tet, aux, glm::dvec3(p), p.w);
        ++r.auxTetFaces;
        ++r.auxFaces;
    }
    std::vector<std::pair<std::array<uint32_t, 3>, double>> auxContacts;  // (neg, pos, plane)
    for (const LeafLink& ll : leafLinks) {
        const uint32_t a = auxId[ll.negLeaf], b = auxId[ll.posLeaf];
        if (a == kNoTet || b == kNoTet || a == b) continue;
        auxContacts.push_back({{a, b, static_cast<uint32_t>(ll.cut)}, ll.area});
    }
    std::sort(auxContacts.begin(), auxContacts.end());
    for (size_t i = 0; i < auxContacts.size();) {
        size_t j = i;
        double area = 0;
        for (; j < auxContacts.size() && auxContacts[j].first == auxContacts[i].first; ++j)
            area += auxContacts[j].second;
        const auto [a, b, c] = auxContacts[i].first;
        i = j;
        if (area < minContact) {
            ++r.droppedContacts;
            continue;
        }
        const Plane& pl = cuts[c].plane;
        g.addFace(a, b, pl.n, pl.d);
        ++r.auxFaces;
    }
    r.averageAuxFaces =
        r.auxCells ? static_cast<double>(auxFacesTotal) / static_cast<double>(r.auxCells) : 0.0;
    g.finalize();
    return r;
}

}  // namespace tetrast::sort
