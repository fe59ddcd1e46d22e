// Convexification (seed paper §6) as a binary space partition of the convex container by
// planes through boundary triangles; see sort/convexify.h for the method. Vertices within
// eps of a cutting plane count as on it (§6: "vertices with a very small distance to P are
// moved onto the cutting plane"), so near-coplanar boundary triangles are not shredded.
//
// The phases, each a function below: the tolerances; the oriented boundary triangles (1) and
// their concavity marks (2); the convex container (3); its BSP over the boundary triangles
// (4: cut choice, region split); the leaves' contacts (5) and their inside/outside classes
// (6); the auxiliary cells (7: merged exterior leaves, or the exterior-only cutting of them
// and its merge); the cells' faces (8); their graph faces (9).
//
// Differences from the seed's formulation (documented in bench/RESULTS.md): by default the
// partition cuts the whole container, not only the exterior sub-volume, and a disconnected
// exterior region is split by planes rather than separated for free; the merge pass undoes
// the cuts whose two sides form one convex exterior cell. SortOptions::exteriorCuts runs the
// seed's exterior-only loop on the exterior leaves instead (sort/convexify_exterior.cpp).
// Both stay 1.3–1.6x above the seed's counts on SPX.
#include "sort/convexify.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <numeric>

#include "core/error.h"
#include "sort/convexify_geometry.h"

namespace tetrast::sort {

namespace {

using namespace cvx;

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

// Facet planes of the convex hull of `pts` (outward unit normals), by the incremental
// algorithm: points within eps of a facet's plane do not see it. Each facet comes with its
// three corners. Empty when the points span no volume.
struct HullFacet {
    Plane plane;
    glm::dvec3 v[3];
};
std::vector<HullFacet> convexHullFacets(std::vector<glm::dvec3> pts, double eps) {
    std::sort(pts.begin(), pts.end(), lexLess);
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    const size_t n = pts.size();
    if (n < 4) return {};
    // Initial tetrahedron: extreme x, the farthest point from that line, then from the plane.
    size_t i0 = 0, i1 = n - 1, i2 = n, i3 = n;
    double best = 0;
    for (size_t i = 0; i < n; ++i) {
        const double d = glm::length(glm::cross(pts[i] - pts[i0], pts[i1] - pts[i0]));
        if (d > best) best = d, i2 = i;
    }
    if (i2 == n || best <= eps * glm::length(pts[i1] - pts[i0])) return {};
    const glm::dvec3 n0 = glm::normalize(glm::cross(pts[i1] - pts[i0], pts[i2] - pts[i0]));
    best = 0;
    for (size_t i = 0; i < n; ++i) {
        const double d = std::abs(glm::dot(pts[i] - pts[i0], n0));
        if (d > best) best = d, i3 = i;
    }
    if (i3 == n || best <= eps) return {};
    struct F {
        uint32_t a, b, c;
        Plane pl;
        bool alive;
    };
    std::vector<F> faces;
    auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
        const glm::dvec3 nn = glm::cross(pts[b] - pts[a], pts[c] - pts[a]);
        const double len = glm::length(nn);
        const glm::dvec3 u = len > 0 ? nn / len : glm::dvec3(0.0);
        faces.push_back({a, b, c, {u, glm::dot(u, pts[a])}, true});
    };
    const glm::dvec3 inner = (pts[i0] + pts[i1] + pts[i2] + pts[i3]) * 0.25;
    const uint32_t t[4] = {static_cast<uint32_t>(i0), static_cast<uint32_t>(i1),
                           static_cast<uint32_t>(i2), static_cast<uint32_t>(i3)};
    const int tf[4][3] = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
    for (const auto& f : tf) {
        uint32_t a = t[f[0]], b = t[f[1]], c = t[f[2]];
        if (glm::dot(glm::cross(pts[b] - pts[a], pts[c] - pts[a]), inner - pts[a]) > 0)
            std::swap(b, c);
        add(a, b, c);
    }
    // Points in a fixed pseudo-random order (deterministic), against O(n²) worst cases.
    std::vector<uint32_t> orderPts(n);
    std::iota(orderPts.begin(), orderPts.end(), 0u);
    SplitMix mix{0x5EEDull};
    for (size_t i = n; i-- > 1;) std::swap(orderPts[i], orderPts[mix.next() % (i + 1)]);
    std::vector<std::pair<uint32_t, uint32_t>> horizon;
    std::vector<uint32_t> visible;
    size_t alive = 4;
    for (uint32_t p : orderPts) {
        if (p == t[0] || p == t[1] || p == t[2] || p == t[3]) continue;
        visible.clear();
        for (uint32_t f = 0; f < faces.size(); ++f)
            if (faces[f].alive && faces[f].pl.dist(pts[p]) > eps) visible.push_back(f);
        if (visible.empty()) continue;
        // Horizon: directed edges of visible faces whose reverse is not on a visible face.
        std::vector<std::pair<uint32_t, uint32_t>> edges;
        for (uint32_t f : visible) {
            const F& x = faces[f];
            edges.push_back({x.a, x.b});
            edges.push_back({x.b, x.c});
            edges.push_back({x.c, x.a});
        }
        std::sort(edges.begin(), edges.end());
        horizon.clear();
        for (const auto& e : edges)
            if (!std::binary_search(edges.begin(), edges.end(), std::make_pair(e.second, e.first)))
                horizon.push_back(e);
        for (uint32_t f : visible) faces[f].alive = false;
        for (const auto& e : horizon) add(e.first, e.second, p);
        alive += horizon.size() - visible.size();
        if (faces.size() > 2 * alive + 64) {
            faces.erase(
                std::remove_if(faces.begin(), faces.end(), [](const F& f) { return !f.alive; }),
                faces.end());
        }
    }
    std::vector<HullFacet> out;
    for (const F& f : faces)
        if (f.alive && glm::length(f.pl.n) > 0)
            out.push_back({f.pl, {pts[f.a], pts[f.b], pts[f.c]}});
    return out;
}

// Graph faces from contact pieces: sorts the (key, area) pairs, sums the areas of equal keys
// and calls add(key) once per key whose total area reaches minContact; the others are
// counted in `dropped` (see SortOptions::minContactRelative).
template <class Key, class Add>
void addSummedContacts(std::vector<std::pair<Key, double>>& contacts, double minContact,
                       size_t& dropped, Add add) {
    std::sort(contacts.begin(), contacts.end());
    for (size_t i = 0; i < contacts.size();) {
        size_t j = i;
        double area = 0;
        for (; j < contacts.size() && contacts[j].first == contacts[i].first; ++j)
            area += contacts[j].second;
        const Key key = contacts[i].first;
        i = j;
        if (area < minContact) {
            ++dropped;
            continue;
        }
        add(key);
    }
}

// The tolerances of one mesh, relative to its bounding-box diagonal.
struct Tolerance {
    double diag;     // bounding-box diagonal
    double eps;      // snap distance to a cutting plane
    double areaEps;  // polygon fragments smaller than this vanish
};

Tolerance meshTolerance(const Bounds3& bb, const SortOptions& options) {
    const double diag = glm::length(bb.extent());
    if (!(diag > 0.0)) throw InputError("convexify: the mesh has an empty bounding box");
    return {diag, options.snapRelative * diag, 1e-12 * diag * diag};
}

// Phase 1: the boundary triangles, oriented outward by the opposite vertex (degenerate faces,
// which have no plane and no relation, are left out).
std::vector<BoundaryTri> orientedBoundaryTriangles(const TetMesh& mesh, const MeshTopology& topo) {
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
        if (!(len > 0.0)) continue;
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
    return tris;
}

// Phase 2 (seed §6.2): a cut through T removes a concavity of the exterior when T has a
// neighbour across an edge with an opening angle below 180° there, i.e. the neighbour's
// far vertex lies behind T's plane (a convex edge of the mesh).
void markConcavities(std::vector<BoundaryTri>& tris, double eps) {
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

// Whether the three corners lie within eps of the plane.
bool onPlane(const Plane& pl, const glm::dvec3 (&v)[3], double eps) {
    return std::abs(pl.dist(v[0])) <= eps && std::abs(pl.dist(v[1])) <= eps &&
           std::abs(pl.dist(v[2])) <= eps;
}

// Phase 3a: the hull container. Adds to `container` every candidate plane that supports the
// mesh (all boundary vertices on or behind it) and is not a container plane yet, and keeps
// the inner side of `faces` (the container so far). Candidates: the boundary triangles (their
// own planes where they support the mesh), then with SortOptions::trueHull the facets of the
// true convex hull of the boundary vertices (those bridging the mesh, which no boundary
// triangle gives).
void cutByHullPlanes(const TetMesh& mesh, const MeshTopology& topo, const SortOptions& options,
                     const std::vector<BoundaryTri>& tris, const Tolerance& tol,
                     std::vector<Plane>& container, std::vector<RegionFace>& faces) {
    const double eps = tol.eps;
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
    Poly pa, pb, onPlanePts;
    std::vector<HullFacet> cand;
    for (const BoundaryTri& t : tris) cand.push_back({t.plane, {t.v[0], t.v[1], t.v[2]}});
    if (options.trueHull)
        for (const HullFacet& h : convexHullFacets(bverts, eps)) cand.push_back(h);
    for (const HullFacet& t : cand) {
        bool known = false;
        for (size_t k = 0; k < container.size() && !known; ++k)
            known = onPlane(container[k], t.v, eps);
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
        for (const RegionFace& f : faces)
            for (const glm::dvec3& v : f.v) crosses |= t.plane.dist(v) > eps;
        if (!crosses) continue;
        std::vector<RegionFace> kept;
        onPlanePts.clear();
        for (const RegionFace& f : faces) {
            splitPoly(f.v, t.plane, eps, pa, pb, &onPlanePts);
            if (pb.size() >= 3 && polyArea(pb) > tol.areaEps) kept.push_back({pb, f.plane, f.flip});
        }
        Poly cap = hullOnPlane(onPlanePts, t.plane.n, eps);
        if (!cap.empty()) kept.push_back({cap, planeId, false});
        faces = std::move(kept);
    }
}

// Phase 3: the root region, the convex container: the bounding box (faces outward), cut by
// the hull planes with Container::Hull, with every boundary triangle that does not lie on a
// container plane as a fragment. The container planes open the plane table `cuts`.
Region containerRegion(const TetMesh& mesh, const MeshTopology& topo, const SortOptions& options,
                       const std::vector<BoundaryTri>& tris, const Tolerance& tol,
                       std::vector<Cut>& cuts, ConvexifyResult& r) {
    const Bounds3 bb = mesh.bounds();
    const glm::dvec3 lo = bb.lo, hi = bb.hi;
    auto P = [&](int i, int j, int k) {
        return glm::dvec3(i ? hi.x : lo.x, j ? hi.y : lo.y, k ? hi.z : lo.z);
    };
    Region root;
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
        const size_t boxPlanes = container.size();
        cutByHullPlanes(mesh, topo, options, tris, tol, container, root.faces);
        r.containerPlanes = container.size() - boxPlanes;
    }
    r.containerVolume = convexVolume(root.faces);
    for (const Plane& c : container) cuts.push_back({c, {}});
    for (uint32_t i = 0; i < tris.size(); ++i) {
        const BoundaryTri& t = tris[i];
        bool onContainer = false;
        for (const Plane& c : container)
            if (onPlane(c, t.v, tol.eps)) {
                onContainer = true;
                break;
            }
        if (!onContainer) root.frags.push_back({{t.v[0], t.v[1], t.v[2]}, i});
    }
    return root;
}

// Phase 4a, the cut choice (seed §6.2): of `cutCandidates` random fragments, the one whose
// triangle's plane straddles the fewest fragments of the region. Candidates are fragments of
// triangles at a concavity when there are any. Returns an index into reg.frags.
size_t chooseCut(const Region& reg, const std::vector<BoundaryTri>& tris,
                 const SortOptions& options, double eps, SplitMix& rng,
                 std::vector<uint32_t>& pool) {
    pool.clear();
    if (options.concavityCuts)
        for (uint32_t i = 0; i < reg.frags.size(); ++i)
            if (tris[reg.frags[i].tri].concavity) pool.push_back(i);
    if (pool.empty())
        for (uint32_t i = 0; i < reg.frags.size(); ++i) pool.push_back(i);
    const size_t candidates = static_cast<size_t>(options.cutCandidates);
    size_t best = 0, bestScore = SIZE_MAX;
    for (size_t c = 0; c < candidates; ++c) {
        const size_t pick = pool[static_cast<size_t>(rng.next() % pool.size())];
        const Plane& pl = tris[reg.frags[pick].tri].plane;
        size_t score = 0;
        for (const Fragment& f : reg.frags) {
            bool above, below;
            sides(f.v, pl, eps, above, below);
            score += above && below ? 1u : 0u;
            if (score >= bestScore) break;
        }
        if (score < bestScore) {
            bestScore = score;
            best = pick;
        }
    }
    return best;
}

// Phase 4b: splits `reg` by the plane of cut `cutId` and pushes the parts onto `work` (the
// negative side below the positive one: depth first, positive side first). Fragments lying
// in the plane are filed under the cut. When the plane only touches the region, the region
// is pushed back whole without those fragments, which are filed under the region face's
// plane they lie on instead (its leaf faces are the ones they can touch). Returns whether
// the plane really cut the region.
bool splitRegion(Region& reg, int32_t cutId, std::vector<Cut>& cuts, const Tolerance& tol,
                 std::vector<Region>& work, Poly& pa, Poly& pb) {
    const double eps = tol.eps;
    const Plane pl = cuts[static_cast<size_t>(cutId)].plane;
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
        bool above, below;
        sides(f.v, pl, eps, above, below);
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
            if (polyArea(pa) > tol.areaEps) pos.frags.push_back({pa, f.tri});
            if (polyArea(pb) > tol.areaEps) neg.frags.push_back({pb, f.tri});
        }
    }
    if (!anyPos || !anyNeg) {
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
        return false;
    }
    splitConvex(reg.faces, pl, cutId, eps, tol.areaEps, pos.faces, neg.faces);
    work.push_back(std::move(neg));
    work.push_back(std::move(pos));
    return true;
}

// Phase 4: the binary space partition of the container: a region is split by the chosen
// boundary plane until no boundary fragment is left in it; the leaves' faces, in the order
// they are finished (depth first). Every cut joins the plane table.
std::vector<std::vector<RegionFace>> partitionContainer(
    Region root, const std::vector<BoundaryTri>& tris, const SortOptions& options,
    const Tolerance& tol, std::vector<Cut>& cuts, SplitMix& rng, ConvexifyResult& r) {
    std::vector<std::vector<RegionFace>> leaves;
    std::vector<Region> work;
    work.push_back(std::move(root));
    Poly pa, pb;
    std::vector<uint32_t> pool;
    while (!work.empty()) {
        Region reg = std::move(work.back());
        work.pop_back();
        if (reg.frags.empty()) {
            leaves.push_back(std::move(reg.faces));
            continue;
        }
        const size_t best = chooseCut(reg, tris, options, tol.eps, rng, pool);
        const int32_t cutId = static_cast<int32_t>(cuts.size());
        cuts.push_back({tris[reg.frags[best].tri].plane, {}});
        if (splitRegion(reg, cutId, cuts, tol, work, pa, pb)) ++r.cuts;
    }
    r.leaves = leaves.size();
    return leaves;
}

// A leaf's contact with a boundary triangle seen from outside the mesh, and a contact between
// two leaves across a plane (negLeaf on its negative side).
struct TetLink {
    uint32_t leaf, tri;
    double area;
    Poly poly;  // the contact polygon
};
struct LeafLink {
    uint32_t negLeaf, posLeaf;
    int32_t cut;
    double area;
    Poly poly;
};
struct LeafContacts {
    std::vector<TetLink> tetLinks;
    std::vector<LeafLink> leafLinks;
    // Per leaf, how many boundary triangles it touches from outside / from inside the mesh.
    std::vector<int> outsideVotes, insideVotes;
};

// Phase 5: the leaf faces by plane give the evidence of inside/outside (the boundary
// triangles they touch, and from which side) and the leaf–leaf contacts.
LeafContacts leafContacts(const std::vector<std::vector<RegionFace>>& leaves,
                          const std::vector<Cut>& cuts, const std::vector<BoundaryTri>& tris,
                          double areaEps) {
    struct FaceRef {
        uint32_t leaf, face;
    };
    std::vector<std::vector<FaceRef>> byCut(cuts.size());
    for (uint32_t l = 0; l < leaves.size(); ++l)
        for (uint32_t f = 0; f < leaves[l].size(); ++f)
            byCut[static_cast<size_t>(leaves[l][f].plane)].push_back({l, f});
    LeafContacts lc;
    lc.outsideVotes.assign(leaves.size(), 0);
    lc.insideVotes.assign(leaves.size(), 0);
    for (size_t c = 0; c < cuts.size(); ++c) {
        const auto& refs = byCut[c];
        if (refs.empty()) continue;
        const glm::dvec3 n = cuts[c].plane.n;
        for (const FaceRef& fr : refs) {
            const RegionFace& face = leaves[fr.leaf][fr.face];
            for (const Fragment& frag : cuts[c].coplanar) {
                const uint32_t ti = frag.tri;
                const BoundaryTri& t = tris[ti];
                Poly contact = overlapPoly(face.v, frag.v, n, cuts[c].plane.d);
                const double area = polyArea(contact);
                if (area <= areaEps) continue;
                const glm::dvec3 faceOut = face.flip ? -n : n;
                if (glm::dot(t.plane.n, faceOut) < 0.0) {
                    ++lc.outsideVotes[fr.leaf];
                    lc.tetLinks.push_back({fr.leaf, ti, area, std::move(contact)});
                } else {
                    ++lc.insideVotes[fr.leaf];
                }
            }
        }
        for (const FaceRef& a : refs) {
            if (leaves[a.leaf][a.face].flip) continue;  // a: negative-side leaf
            for (const FaceRef& b : refs) {
                if (!leaves[b.leaf][b.face].flip) continue;
                Poly contact = overlapPoly(leaves[a.leaf][a.face].v, leaves[b.leaf][b.face].v, n,
                                           cuts[c].plane.d);
                const double area = polyArea(contact);
                if (area > areaEps)
                    lc.leafLinks.push_back(
                        {a.leaf, b.leaf, static_cast<int32_t>(c), area, std::move(contact)});
            }
        }
    }
    return lc;
}

// Per leaf: outside the mesh or not, the mean of its face vertices and its volume.
struct LeafClasses {
    std::vector<uint8_t> outside;
    std::vector<glm::dvec3> centroid;
    std::vector<double> volume;
};

// Phase 6: classifies the leaves by their votes (the winding number of the boundary around
// the leaf's vertex mean decides when the votes are missing or conflict), and sums the
// interior and exterior volumes.
LeafClasses classifyLeaves(const std::vector<std::vector<RegionFace>>& leaves,
                           const std::vector<BoundaryTri>& tris, const LeafContacts& lc,
                           ConvexifyResult& r) {
    LeafClasses cls;
    cls.outside.assign(leaves.size(), 0);
    cls.centroid.resize(leaves.size());
    cls.volume.assign(leaves.size(), 0.0);
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        glm::dvec3 c(0.0);
        size_t nv = 0;
        for (const RegionFace& f : leaves[l])
            for (const glm::dvec3& v : f.v) c += v, ++nv;
        c /= static_cast<double>(std::max<size_t>(nv, 1));
        const int outV = lc.outsideVotes[l], inV = lc.insideVotes[l];
        bool out;
        if (outV > 0 && inV == 0)
            out = true;
        else if (inV > 0 && outV == 0)
            out = false;
        else
            out = std::abs(windingNumber(tris, c)) < 0.5;
        // Leaf volume: tetrahedra fanned from the interior point (faces are convex).
        double vol = 0;
        for (const RegionFace& f : leaves[l])
            for (size_t i = 1; i + 1 < f.v.size(); ++i)
                vol += std::abs(glm::dot(f.v[0] - c, glm::cross(f.v[i] - c, f.v[i + 1] - c))) / 6.0;
        (out ? r.exteriorVolume : r.interiorVolume) += vol;
        if (outV > 0 && inV > 0) ++r.conflictingLeaves;
        cls.outside[l] = out ? 1 : 0;
        cls.centroid[l] = c;
        cls.volume[l] = vol;
        if (out) ++r.exteriorLeaves;
    }
    return cls;
}

// The mean number of distinct (plane, side) faces per auxiliary cell; sorts the lists.
double averageDistinctFaces(std::vector<std::vector<std::pair<int32_t, bool>>>& facePlanes,
                            size_t auxCells) {
    size_t total = 0;
    for (auto& fp : facePlanes) {
        std::sort(fp.begin(), fp.end());
        total += static_cast<size_t>(std::unique(fp.begin(), fp.end()) - fp.begin());
    }
    return auxCells ? static_cast<double>(total) / static_cast<double>(auxCells) : 0.0;
}

// Contact pieces between auxiliary cells and the graph faces they become.
struct AuxContacts {
    std::vector<std::pair<std::pair<uint32_t, uint32_t>, double>> tet;  // (tri, aux cell)
    std::vector<std::pair<std::array<uint32_t, 3>, double>> aux;        // (neg, pos, plane)
};

// Phase 9: the graph faces of the auxiliary cells, each contact once (areas summed over
// its pieces); contacts smaller than minContactRelative · diag² are dropped (SortOptions).
// Aux–tet faces take the tet's outward face plane, aux–aux faces the cut's plane.
void addAuxGraphFaces(const TetMesh& mesh, const std::vector<BoundaryTri>& tris,
                      const std::vector<Cut>& cuts, const SortOptions& options,
                      const Tolerance& tol, AuxContacts& contacts, ConvexifyResult& r,
                      CellGraph& g) {
    const double minContact = options.minContactRelative * tol.diag * tol.diag;
    addSummedContacts(contacts.tet, minContact, r.droppedContacts, [&](const auto& key) {
        const auto [tri, aux] = key;
        const BoundaryTri& t = tris[tri];
        const glm::dvec4 p = outwardFacePlane(mesh, t.tet, t.face);
        g.addFace(t.tet, aux, glm::dvec3(p), p.w);
        ++r.auxTetFaces;
        ++r.auxFaces;
    });
    addSummedContacts(contacts.aux, minContact, r.droppedContacts, [&](const auto& key) {
        const auto [a, b, c] = key;
        const Plane& pl = cuts[c].plane;
        g.addFace(a, b, pl.n, pl.d);
        ++r.auxFaces;
    });
}

// Phase 7 (default): the exterior leaves become the auxiliary cells, neighbours with a convex
// union merged first (SortOptions::mergeAuxCells; the BSP analogue of the seed's rule that a
// cut must remove a concavity: a plane that splits a region also splits exterior parts that
// needed no cut, and leaves thin wedges where it grazes the boundary). Adds the cells to `g`
// (ids after the tets, in leaf order of the merged cells, centroids volume-weighted) and
// returns per leaf its cell id (kNoTet inside the mesh).
std::vector<uint32_t> mergedLeafCells(const std::vector<std::vector<RegionFace>>& leaves,
                                      const LeafClasses& cls, const LeafContacts& lc,
                                      const std::vector<Cut>& cuts, const SortOptions& options,
                                      double eps, ConvexifyResult& r, CellGraph& g) {
    std::vector<uint32_t> root(leaves.size());
    std::iota(root.begin(), root.end(), 0u);
    auto find = [&](uint32_t x) {
        while (root[x] != x) x = root[x] = root[root[x]];
        return x;
    };
    std::vector<MergeCell> cell(leaves.size());
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        if (!cls.outside[l]) continue;
        MergeCell& m = cell[l];
        for (const RegionFace& f : leaves[l]) {
            const Plane& p = cuts[static_cast<size_t>(f.plane)].plane;
            m.planes.push_back(f.flip ? Plane{-p.n, -p.d} : p);
            for (const glm::dvec3& v : f.v) m.verts.push_back(v);
        }
        m.weighted = cls.centroid[l] * cls.volume[l];
        m.volume = cls.volume[l];
    }
    if (options.mergeAuxCells) {
        std::vector<MergeLink> links;
        for (const LeafLink& ll : lc.leafLinks)
            if (cls.outside[ll.negLeaf] && cls.outside[ll.posLeaf])
                links.push_back({ll.negLeaf, ll.posLeaf, ll.cut, ll.area});
        r.merges = mergeConvexUnions(cell, links, cuts, eps, root);
    }
    std::vector<uint32_t> auxId(leaves.size(), kNoTet);
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        if (!cls.outside[l] || find(l) != l) continue;
        auxId[l] = g.cellCount++;
        const MergeCell& m = cell[l];
        g.centroid.push_back(m.volume > 0 ? m.weighted / m.volume : cls.centroid[l]);
        ++r.auxCells;
    }
    for (uint32_t l = 0; l < leaves.size(); ++l)
        if (cls.outside[l]) auxId[l] = auxId[find(l)];
    TETRAST_CHECK_EQ(g.centroid.size(), size_t{g.cellCount});
    return auxId;
}

// Phase 8 (default): the faces of the merged cells (member faces not lying against another
// member) into r.auxCellFaces and r.averageAuxFaces, and the cells' contact pieces.
AuxContacts mergedLeafFaces(const std::vector<std::vector<RegionFace>>& leaves,
                            const LeafClasses& cls, const LeafContacts& lc,
                            const std::vector<uint32_t>& auxId, uint32_t tetCount,
                            ConvexifyResult& r) {
    std::vector<std::vector<uint8_t>> internal(leaves.size());
    for (uint32_t l = 0; l < leaves.size(); ++l) internal[l].assign(leaves[l].size(), 0);
    for (const LeafLink& ll : lc.leafLinks) {
        if (!cls.outside[ll.negLeaf] || !cls.outside[ll.posLeaf]) continue;
        if (auxId[ll.negLeaf] != auxId[ll.posLeaf]) continue;
        for (uint32_t l : {ll.negLeaf, ll.posLeaf})
            for (size_t f = 0; f < leaves[l].size(); ++f)
                if (leaves[l][f].plane == ll.cut) internal[l][f] = 1;
    }
    r.auxCellFaces.assign(r.auxCells, {});
    std::vector<std::vector<std::pair<int32_t, bool>>> facePlanes(r.auxCells);
    for (uint32_t l = 0; l < leaves.size(); ++l) {
        if (!cls.outside[l]) continue;
        const size_t a = auxId[l] - tetCount;
        for (size_t f = 0; f < leaves[l].size(); ++f) {
            if (internal[l][f]) continue;
            r.auxCellFaces[a].push_back(leaves[l][f].v);
            facePlanes[a].push_back({leaves[l][f].plane, leaves[l][f].flip});
        }
    }
    r.averageAuxFaces = averageDistinctFaces(facePlanes, r.auxCells);
    AuxContacts contacts;
    for (const TetLink& tl : lc.tetLinks)
        if (auxId[tl.leaf] != kNoTet) contacts.tet.push_back({{tl.tri, auxId[tl.leaf]}, tl.area});
    for (const LeafLink& ll : lc.leafLinks) {
        const uint32_t a = auxId[ll.negLeaf], b = auxId[ll.posLeaf];
        if (a == kNoTet || b == kNoTet || a == b) continue;
        contacts.aux.push_back({{a, b, static_cast<uint32_t>(ll.cut)}, ll.area});
    }
    return contacts;
}

// The exterior as atoms for the exterior-only cutting, with their contacts.
struct Exterior {
    std::vector<Atom> atoms;
    std::vector<TetContact> tcs;
    std::vector<AtomContact> acs;
    std::vector<uint32_t> cellOf;  // per atom: its auxiliary cell
    size_t cellCount = 0;
    std::vector<std::vector<glm::dvec3>> cellVerts;  // per cell, its distinct vertices
};

// Phase 7a (SortOptions::exteriorCuts): the seed's exterior-only cutting
// (sort/convexify_exterior.cpp) on the exterior leaves as atoms: the BSP only decomposes the
// exterior into convex pieces. Moves the leaves' contact polygons.
Exterior cutExteriorLeaves(const std::vector<std::vector<RegionFace>>& leaves,
                           const LeafClasses& cls, LeafContacts& lc, std::vector<Cut>& cuts,
                           const std::vector<BoundaryTri>& tris, const SortOptions& options,
                           const Tolerance& tol, SplitMix& rng, ConvexifyResult& r) {
    Exterior ex;
    std::vector<uint32_t> atomOfLeaf(leaves.size(), kNoTet);
    for (uint32_t l = 0; l < leaves.size(); ++l)
        if (cls.outside[l]) {
            atomOfLeaf[l] = static_cast<uint32_t>(ex.atoms.size());
            ex.atoms.push_back({leaves[l]});
        }
    for (TetLink& tl : lc.tetLinks)
        if (cls.outside[tl.leaf])
            ex.tcs.push_back({atomOfLeaf[tl.leaf], tl.tri, std::move(tl.poly)});
    for (LeafLink& ll : lc.leafLinks)
        if (cls.outside[ll.negLeaf] && cls.outside[ll.posLeaf])
            ex.acs.push_back(
                {atomOfLeaf[ll.negLeaf], atomOfLeaf[ll.posLeaf], ll.cut, std::move(ll.poly)});
    const ExteriorParams ep{tol.eps, tol.areaEps, options.cutCandidates, options.concavityCuts};
    const ExteriorResult er = cutExterior(ex.atoms, ex.tcs, ex.acs, cuts, tris, ep, rng);
    r.exteriorCuts = er.cuts;
    r.separations = er.separations;
    r.atoms = er.atomsAfter;
    r.rejectedCuts = er.rejected;
    ex.cellOf = er.cellOf;
    ex.cellCount = er.cells;
    return ex;
}

// The distinct vertices of every cell of `ex` (lexicographic order).
void collectCellVertices(Exterior& ex) {
    ex.cellVerts.assign(ex.cellCount, {});
    for (uint32_t a = 0; a < ex.atoms.size(); ++a)
        for (const RegionFace& f : ex.atoms[a].faces)
            ex.cellVerts[ex.cellOf[a]].insert(ex.cellVerts[ex.cellOf[a]].end(), f.v.begin(),
                                              f.v.end());
    for (auto& cv : ex.cellVerts) {
        std::sort(cv.begin(), cv.end(), lexLess);
        cv.erase(std::unique(cv.begin(), cv.end()), cv.end());
    }
}

// A face's outward plane, and whether that plane supports a cell (every vertex of it within
// 16 eps on or behind the plane; the other faces lie between two atoms of the cell).
Plane outwardPlane(const std::vector<Cut>& cuts, const RegionFace& f) {
    const Plane& p = cuts[static_cast<size_t>(f.plane)].plane;
    return f.flip ? Plane{-p.n, -p.d} : p;
}
bool supports(const Plane& out, const std::vector<glm::dvec3>& cv, double eps) {
    const double supportTol = 16.0 * eps;
    for (const glm::dvec3& v : cv)
        if (out.dist(v) > supportTol) return false;
    return true;
}

// Phase 7b (exteriorCuts): a cut through S also divides parts of S that needed no cut (the
// seed cuts the whole sub-volume); neighbouring cells with a convex union are merged again
// and the cell ids compacted. Returns the number of merges.
size_t mergeExteriorCells(Exterior& ex, const std::vector<Cut>& cuts, double eps) {
    std::vector<MergeCell> mc(ex.cellCount);
    std::vector<std::vector<std::pair<int32_t, bool>>> seen(ex.cellCount);
    for (uint32_t a = 0; a < ex.atoms.size(); ++a) {
        const uint32_t c = ex.cellOf[a];
        for (const RegionFace& f : ex.atoms[a].faces) {
            const std::pair<int32_t, bool> key{f.plane, f.flip};
            if (std::find(seen[c].begin(), seen[c].end(), key) != seen[c].end()) continue;
            seen[c].push_back(key);
            const Plane out = outwardPlane(cuts, f);
            if (supports(out, ex.cellVerts[c], eps)) mc[c].planes.push_back(out);
        }
    }
    for (uint32_t c = 0; c < ex.cellCount; ++c) mc[c].verts = ex.cellVerts[c];
    std::vector<MergeLink> links;
    for (const AtomContact& ac : ex.acs)
        if (!ac.poly.empty() && ex.cellOf[ac.neg] != ex.cellOf[ac.pos])
            links.push_back({ex.cellOf[ac.neg], ex.cellOf[ac.pos], ac.plane, polyArea(ac.poly)});
    std::vector<uint32_t> root(ex.cellCount);
    std::iota(root.begin(), root.end(), 0u);
    const size_t merges = mergeConvexUnions(mc, links, cuts, eps, root);
    std::vector<uint32_t> compact(ex.cellCount, kNoTet);
    size_t next = 0;
    for (uint32_t c = 0; c < ex.cellCount; ++c) {
        uint32_t x = c;
        while (root[x] != x) x = root[x];
        if (compact[x] == kNoTet) compact[x] = static_cast<uint32_t>(next++);
        compact[c] = compact[x];
    }
    for (uint32_t& c : ex.cellOf) c = compact[c];
    ex.cellCount = next;
    return merges;
}

// Phase 8a (exteriorCuts): the cells join `g` after the tets, with centroids volume-weighted
// over their atoms (the vertex mean for a cell without volume).
void addExteriorCells(const Exterior& ex, CellGraph& g) {
    std::vector<glm::dvec3> weighted(ex.cellCount, glm::dvec3(0.0));
    std::vector<double> volume(ex.cellCount, 0.0);
    for (uint32_t a = 0; a < ex.atoms.size(); ++a) {
        const uint32_t c = ex.cellOf[a];
        glm::dvec3 m(0.0);
        size_t nv = 0;
        for (const RegionFace& f : ex.atoms[a].faces)
            for (const glm::dvec3& v : f.v) m += v, ++nv;
        m /= static_cast<double>(std::max<size_t>(nv, 1));
        const double vol = convexVolume(ex.atoms[a].faces);
        weighted[c] += m * vol;
        volume[c] += vol;
    }
    for (uint32_t c = 0; c < ex.cellCount; ++c) {
        const std::vector<glm::dvec3>& cv = ex.cellVerts[c];
        glm::dvec3 mean(0.0);
        for (const glm::dvec3& v : cv) mean += v;
        mean /= static_cast<double>(std::max<size_t>(cv.size(), 1));
        g.centroid.push_back(volume[c] > 0 ? weighted[c] / volume[c] : mean);
        ++g.cellCount;
    }
}

// Phase 8b (exteriorCuts): the cells' faces (atom faces on planes that support the whole
// cell) into r.auxCellFaces and r.averageAuxFaces, and the cells' contact pieces (cell ids
// from `base`).
AuxContacts exteriorCellFaces(const Exterior& ex, const std::vector<Cut>& cuts, double eps,
                              uint32_t base, ConvexifyResult& r) {
    r.auxCellFaces.assign(ex.cellCount, {});
    std::vector<std::vector<std::pair<int32_t, bool>>> facePlanes(ex.cellCount);
    for (uint32_t a = 0; a < ex.atoms.size(); ++a) {
        const uint32_t c = ex.cellOf[a];
        for (const RegionFace& f : ex.atoms[a].faces) {
            if (!supports(outwardPlane(cuts, f), ex.cellVerts[c], eps)) continue;
            r.auxCellFaces[c].push_back(f.v);
            facePlanes[c].push_back({f.plane, f.flip});
        }
    }
    r.averageAuxFaces = averageDistinctFaces(facePlanes, r.auxCells);
    AuxContacts contacts;
    for (const TetContact& tc : ex.tcs)
        if (!tc.poly.empty())
            contacts.tet.push_back({{tc.tri, base + ex.cellOf[tc.atom]}, polyArea(tc.poly)});
    for (const AtomContact& ac : ex.acs) {
        if (ac.poly.empty()) continue;
        const uint32_t a = ex.cellOf[ac.neg], b = ex.cellOf[ac.pos];
        if (a == b) continue;
        contacts.aux.push_back(
            {{base + a, base + b, static_cast<uint32_t>(ac.plane)}, polyArea(ac.poly)});
    }
    return contacts;
}

}  // namespace

// The phases: tolerances → oriented boundary triangles → concavity marks → the container →
// its BSP over the boundary triangles → leaf contacts → leaf classes → the auxiliary cells
// (merged exterior leaves, or the exterior-only cutting of them and its merge) → their faces
// → their graph faces.
ConvexifyResult convexify(const TetMesh& mesh, const MeshTopology& topo, const SortOptions& options,
                          CellGraph& g) {
    ConvexifyResult r;
    r.boundaryTriangles = topo.boundary.size();
    if (topo.convex) {
        // S0 is empty (seed §6.1): nothing to add.
        r.alreadyConvex = true;
        return r;
    }
    const Tolerance tol = meshTolerance(mesh.bounds(), options);
    std::vector<BoundaryTri> tris = orientedBoundaryTriangles(mesh, topo);
    markConcavities(tris, tol.eps);
    std::vector<Cut> cuts;  // every plane a region face lies on: container planes, then cuts
    Region root = containerRegion(mesh, topo, options, tris, tol, cuts, r);
    SplitMix rng{options.seed};
    const std::vector<std::vector<RegionFace>> leaves =
        partitionContainer(std::move(root), tris, options, tol, cuts, rng, r);
    LeafContacts lc = leafContacts(leaves, cuts, tris, tol.areaEps);
    const LeafClasses cls = classifyLeaves(leaves, tris, lc, r);
    AuxContacts contacts;
    if (options.exteriorCuts) {
        Exterior ex = cutExteriorLeaves(leaves, cls, lc, cuts, tris, options, tol, rng, r);
        collectCellVertices(ex);
        if (options.mergeAuxCells) {
            r.merges = mergeExteriorCells(ex, cuts, tol.eps);
            collectCellVertices(ex);
        }
        r.auxCells = ex.cellCount;
        const uint32_t base = g.cellCount;
        addExteriorCells(ex, g);
        contacts = exteriorCellFaces(ex, cuts, tol.eps, base, r);
        addAuxGraphFaces(mesh, tris, cuts, options, tol, contacts, r, g);
        TETRAST_CHECK_EQ(g.centroid.size(), size_t{g.cellCount});
    } else {
        const std::vector<uint32_t> auxId =
            mergedLeafCells(leaves, cls, lc, cuts, options, tol.eps, r, g);
        contacts = mergedLeafFaces(leaves, cls, lc, auxId, g.tetCount, r);
        addAuxGraphFaces(mesh, tris, cuts, options, tol, contacts, r, g);
    }
    g.finalize();
    return r;
}

}  // namespace tetrast::sort
