// The seed's exterior-only cutting (convexification paper §6.1–6.2):
//
//   repeat: if a sub-volume S is disconnected, separate a connected component (free);
//           else if S is concave, cut it by the plane P of a boundary triangle T of S that
//           splits S into two non-empty parts (only S is cut, not the rest of the exterior)
//   until every sub-volume is convex and connected.
//
// S is a connected set of convex atoms (see convexify_geometry.h), so the seed's polygon
// operations reduce to convex ones: cutting S by P splits each atom P crosses (its cap is
// the atom's share of the cross-section, and the contact between the two halves), and
// splits the contact polygons of those atoms. Components follow the atom–atom contacts.
// S is convex exactly when the plane of every boundary triangle it touches supports it
// (no vertex of S behind the plane): its remaining faces lie on container planes and on
// earlier cuts, which support it by construction, and a connected set whose boundary lies
// on supporting planes is convex. Those non-supporting triangles are the cut candidates;
// §6.2 prefers the ones at a concavity, and of `candidates` random picks the plane that
// straddles the fewest boundary triangles of S wins.
#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "sort/convexify_geometry.h"

namespace tetrast::sort::cvx {

namespace {

constexpr uint32_t kNone = ~0u;

// Signed-distance range of a polygon to a plane, with the snap tolerance.
void sides(const Poly& p, const Plane& pl, double eps, bool& above, bool& below) {
    above = below = false;
    for (const glm::dvec3& v : p) {
        const double d = pl.dist(v);
        above |= d > eps;
        below |= d < -eps;
    }
}

bool lexLess(const glm::dvec3& a, const glm::dvec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
}

}  // namespace

ExteriorResult cutExterior(std::vector<Atom>& atoms, std::vector<TetContact>& tetContacts,
                           std::vector<AtomContact>& atomContacts, std::vector<Cut>& cuts,
                           const std::vector<BoundaryTri>& tris, const ExteriorParams& params,
                           SplitMix& rng) {
    const double eps = params.eps, areaEps = params.areaEps;
    std::vector<std::vector<uint32_t>> atomTc(atoms.size()), atomAc(atoms.size());
    for (uint32_t i = 0; i < tetContacts.size(); ++i) atomTc[tetContacts[i].atom].push_back(i);
    for (uint32_t i = 0; i < atomContacts.size(); ++i) {
        atomAc[atomContacts[i].neg].push_back(i);
        atomAc[atomContacts[i].pos].push_back(i);
    }

    ExteriorResult res;
    std::vector<std::vector<uint32_t>> work;
    std::vector<uint32_t> stamp(atoms.size(), kNone);  // set membership for the BFS
    uint32_t stampId = 0;
    // Splits `set` into connected components (atom–atom contacts of positive area) and
    // pushes them; returns their number.
    auto separate = [&](std::vector<uint32_t>& set) {
        const uint32_t in = stampId++, done = stampId++;
        stamp.resize(atoms.size(), kNone);
        for (uint32_t a : set) stamp[a] = in;
        size_t parts = 0;
        for (uint32_t seed : set) {
            if (stamp[seed] != in) continue;
            std::vector<uint32_t> comp{seed};
            stamp[seed] = done;
            for (size_t h = 0; h < comp.size(); ++h)
                for (uint32_t ci : atomAc[comp[h]]) {
                    const AtomContact& c = atomContacts[ci];
                    if (c.poly.empty()) continue;
                    const uint32_t o = c.neg == comp[h] ? c.pos : c.neg;
                    if (stamp[o] == in) {
                        stamp[o] = done;
                        comp.push_back(o);
                    }
                }
            work.push_back(std::move(comp));
            ++parts;
        }
        return parts;
    };
    {
        std::vector<uint32_t> all(atoms.size());
        std::iota(all.begin(), all.end(), 0u);
        const size_t parts = separate(all);
        res.separations += parts > 0 ? parts - 1 : 0;
    }

    std::vector<uint32_t> triStamp(tris.size(), kNone);
    uint32_t triStampId = 0;
    std::vector<uint32_t> subTris, pool, cand, posSet, negSet;
    std::vector<glm::dvec3> verts;
    std::vector<std::vector<uint32_t>> finals;
    Poly pa, pb;
    while (!work.empty()) {
        std::vector<uint32_t> S = std::move(work.back());
        work.pop_back();
        // Vertices of S (deduplicated: neighbouring atoms share most of them).
        verts.clear();
        for (uint32_t a : S)
            for (const RegionFace& f : atoms[a].faces)
                verts.insert(verts.end(), f.v.begin(), f.v.end());
        std::sort(verts.begin(), verts.end(), lexLess);
        verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
        // Boundary triangles S touches, and those whose plane does not support S.
        const uint32_t ts = triStampId++;
        subTris.clear();
        for (uint32_t a : S)
            for (uint32_t ci : atomTc[a]) {
                const TetContact& c = tetContacts[ci];
                if (c.poly.empty() || triStamp[c.tri] == ts) continue;
                triStamp[c.tri] = ts;
                subTris.push_back(c.tri);
            }
        std::sort(subTris.begin(), subTris.end());
        pool.clear();
        for (uint32_t t : subTris) {
            const Plane& pl = tris[t].plane;
            for (const glm::dvec3& v : verts)
                if (pl.dist(v) < -eps) {
                    pool.push_back(t);
                    break;
                }
        }
        for (;;) {
            if (pool.empty()) {
                finals.push_back(std::move(S));
                break;
            }
            cand.clear();
            if (params.concavityCuts)
                for (uint32_t t : pool)
                    if (tris[t].concavity) cand.push_back(t);
            if (cand.empty()) cand = pool;
            // §6.2: of the random candidates, the plane straddling the fewest triangles of S.
            uint32_t best = cand[0];
            size_t bestScore = SIZE_MAX;
            for (int k = 0; k < params.candidates; ++k) {
                const uint32_t pick = cand[static_cast<size_t>(rng.next() % cand.size())];
                const Plane& pl = tris[pick].plane;
                const uint32_t st = triStampId++;
                size_t score = 0;
                for (uint32_t a : S) {
                    for (uint32_t ci : atomTc[a]) {
                        const TetContact& c = tetContacts[ci];
                        if (c.poly.empty() || triStamp[c.tri] == st) continue;
                        bool above, below;
                        sides(c.poly, pl, eps, above, below);
                        if (above && below) {
                            triStamp[c.tri] = st;
                            ++score;
                        }
                    }
                    if (score >= bestScore) break;
                }
                if (score < bestScore) {
                    bestScore = score;
                    best = pick;
                }
            }
            const Plane P = tris[best].plane;
            const int32_t cutId = static_cast<int32_t>(cuts.size());
            cuts.push_back({P, {}});
            ++res.cuts;

            posSet.clear();
            negSet.clear();
            for (uint32_t a : S) {
                bool above = false, below = false;
                for (const RegionFace& f : atoms[a].faces) {
                    bool ab, be;
                    sides(f.v, P, eps, ab, be);
                    above |= ab;
                    below |= be;
                }
                if (!below || !above) {
                    (below ? negSet : posSet).push_back(a);
                    continue;
                }
                std::vector<RegionFace> pf, nf;
                splitConvex(atoms[a].faces, P, cutId, eps, areaEps, pf, nf);
                if (nf.size() < 4 || pf.size() < 4) {
                    // A sliver on one side only (within the snap distance): keep it whole.
                    (nf.size() < 4 ? posSet : negSet).push_back(a);
                    continue;
                }
                const uint32_t q = static_cast<uint32_t>(atoms.size());
                Poly cap;
                for (const RegionFace& f : pf)
                    if (f.plane == cutId) cap = f.v;
                atoms[a].faces = std::move(pf);
                atoms.push_back({std::move(nf)});
                atomTc.emplace_back();
                atomAc.emplace_back();
                // Tet contacts of a: each goes to its side, or is split in two.
                std::vector<uint32_t> list = std::move(atomTc[a]);
                atomTc[a].clear();
                for (uint32_t ci : list) {
                    if (tetContacts[ci].poly.empty()) continue;
                    bool ab, be;
                    sides(tetContacts[ci].poly, P, eps, ab, be);
                    if (!be) {
                        atomTc[a].push_back(ci);
                    } else if (!ab) {
                        tetContacts[ci].atom = q;
                        atomTc[q].push_back(ci);
                    } else {
                        splitPoly(tetContacts[ci].poly, P, eps, pa, pb, nullptr);
                        const uint32_t tri = tetContacts[ci].tri;
                        tetContacts[ci].poly = polyArea(pa) > areaEps ? pa : Poly{};
                        if (!tetContacts[ci].poly.empty()) atomTc[a].push_back(ci);
                        if (polyArea(pb) > areaEps) {
                            atomTc[q].push_back(static_cast<uint32_t>(tetContacts.size()));
                            tetContacts.push_back({q, tri, pb});
                        }
                    }
                }
                // Atom contacts of a likewise; the partner keeps its end.
                list = std::move(atomAc[a]);
                atomAc[a].clear();
                for (uint32_t ci : list) {
                    AtomContact& c = atomContacts[ci];
                    if (c.poly.empty()) continue;
                    bool ab, be;
                    sides(c.poly, P, eps, ab, be);
                    if (!be) {
                        atomAc[a].push_back(ci);
                    } else if (!ab) {
                        (c.neg == a ? c.neg : c.pos) = q;
                        atomAc[q].push_back(ci);
                    } else {
                        splitPoly(c.poly, P, eps, pa, pb, nullptr);
                        AtomContact neg = c;
                        (neg.neg == a ? neg.neg : neg.pos) = q;
                        neg.poly = pb;
                        const uint32_t other = c.neg == a ? c.pos : c.neg;
                        c.poly = polyArea(pa) > areaEps ? pa : Poly{};
                        if (!c.poly.empty()) atomAc[a].push_back(ci);
                        if (polyArea(pb) > areaEps) {
                            const uint32_t ni = static_cast<uint32_t>(atomContacts.size());
                            atomAc[q].push_back(ni);
                            atomAc[other].push_back(ni);
                            atomContacts.push_back(std::move(neg));
                        }
                    }
                }
                // The two halves touch across the cap (q on the negative side).
                if (polyArea(cap) > areaEps) {
                    const uint32_t ni = static_cast<uint32_t>(atomContacts.size());
                    atomContacts.push_back({q, a, cutId, std::move(cap)});
                    atomAc[a].push_back(ni);
                    atomAc[q].push_back(ni);
                }
                posSet.push_back(a);
                negSet.push_back(q);
            }
            if (posSet.empty() || negSet.empty()) {
                // No progress: what lies behind the plane is only slivers thinner than the
                // snap distance (S was left unchanged). Try the other candidates.
                ++res.rejected;
                --res.cuts;
                cuts.pop_back();
                pool.erase(std::remove(pool.begin(), pool.end(), best), pool.end());
                continue;
            }
            for (std::vector<uint32_t>* side : {&negSet, &posSet}) {
                const size_t parts = separate(*side);
                res.separations += parts > 0 ? parts - 1 : 0;
            }
            break;
        }
    }

    res.cellOf.assign(atoms.size(), kNone);
    for (uint32_t c = 0; c < finals.size(); ++c)
        for (uint32_t a : finals[c]) res.cellOf[a] = c;
    res.cells = finals.size();
    res.atomsAfter = atoms.size();
    return res;
}

}  // namespace tetrast::sort::cvx
