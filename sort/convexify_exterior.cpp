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

// The state of one exterior-only cutting: the atoms and contact lists being cut, the
// per-atom contact indices, the work list of sub-volumes and the finished ones.
struct ExteriorCutter {
    std::vector<Atom>& atoms;
    std::vector<TetContact>& tetContacts;
    std::vector<AtomContact>& atomContacts;
    std::vector<Cut>& cuts;
    const std::vector<BoundaryTri>& tris;
    const ExteriorParams& params;
    SplitMix& rng;
    ExteriorResult res;
    std::vector<std::vector<uint32_t>> atomTc, atomAc;  // per atom: its contacts
    std::vector<std::vector<uint32_t>> work;            // sub-volumes still to examine
    std::vector<std::vector<uint32_t>> finals;          // convex, connected sub-volumes
    std::vector<uint32_t> stamp;                        // set membership for the BFS
    uint32_t stampId = 0;
    std::vector<uint32_t> triStamp;
    uint32_t triStampId = 0;
    std::vector<uint32_t> subTris, pool, cand, posSet, negSet;
    std::vector<glm::dvec3> verts;
    Poly pa, pb;

    ExteriorCutter(std::vector<Atom>& atoms_, std::vector<TetContact>& tetContacts_,
                   std::vector<AtomContact>& atomContacts_, std::vector<Cut>& cuts_,
                   const std::vector<BoundaryTri>& tris_, const ExteriorParams& params_,
                   SplitMix& rng_)
        : atoms(atoms_),
          tetContacts(tetContacts_),
          atomContacts(atomContacts_),
          cuts(cuts_),
          tris(tris_),
          params(params_),
          rng(rng_),
          atomTc(atoms_.size()),
          atomAc(atoms_.size()),
          stamp(atoms_.size(), kNone),
          triStamp(tris_.size(), kNone) {
        for (uint32_t i = 0; i < tetContacts.size(); ++i) atomTc[tetContacts[i].atom].push_back(i);
        for (uint32_t i = 0; i < atomContacts.size(); ++i) {
            atomAc[atomContacts[i].neg].push_back(i);
            atomAc[atomContacts[i].pos].push_back(i);
        }
    }

    // Splits `set` into connected components (atom–atom contacts of positive area), pushes
    // them onto the work list and counts the free separations.
    void separate(const std::vector<uint32_t>& set) {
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
        res.separations += parts > 0 ? parts - 1 : 0;
    }

    // The cut candidates of S into `pool`: the boundary triangles S touches whose plane does
    // not support S (a vertex of S behind it), in index order.
    void candidatePool(const std::vector<uint32_t>& S) {
        // Vertices of S (deduplicated: neighbouring atoms share most of them).
        verts.clear();
        for (uint32_t a : S)
            for (const RegionFace& f : atoms[a].faces)
                verts.insert(verts.end(), f.v.begin(), f.v.end());
        std::sort(verts.begin(), verts.end(), lexLess);
        verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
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
                if (pl.dist(v) < -params.eps) {
                    pool.push_back(t);
                    break;
                }
        }
    }

    // §6.2: of the random candidates (those at a concavity when there are any), the plane
    // straddling the fewest boundary triangles of S.
    uint32_t chooseCut(const std::vector<uint32_t>& S) {
        cand.clear();
        if (params.concavityCuts)
            for (uint32_t t : pool)
                if (tris[t].concavity) cand.push_back(t);
        if (cand.empty()) cand = pool;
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
                    sides(c.poly, pl, params.eps, above, below);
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
        return best;
    }

    // Tet contacts of atom a after its negative half became atom q: each goes to its side,
    // or is split in two.
    void splitTetContacts(uint32_t a, uint32_t q, const Plane& P) {
        std::vector<uint32_t> list = std::move(atomTc[a]);
        atomTc[a].clear();
        for (uint32_t ci : list) {
            if (tetContacts[ci].poly.empty()) continue;
            bool ab, be;
            sides(tetContacts[ci].poly, P, params.eps, ab, be);
            if (!be) {
                atomTc[a].push_back(ci);
            } else if (!ab) {
                tetContacts[ci].atom = q;
                atomTc[q].push_back(ci);
            } else {
                splitPoly(tetContacts[ci].poly, P, params.eps, pa, pb, nullptr);
                const uint32_t tri = tetContacts[ci].tri;
                tetContacts[ci].poly = polyArea(pa) > params.areaEps ? pa : Poly{};
                if (!tetContacts[ci].poly.empty()) atomTc[a].push_back(ci);
                if (polyArea(pb) > params.areaEps) {
                    atomTc[q].push_back(static_cast<uint32_t>(tetContacts.size()));
                    tetContacts.push_back({q, tri, pb});
                }
            }
        }
    }

    // Atom contacts of a likewise; the partner keeps its end.
    void splitAtomContacts(uint32_t a, uint32_t q, const Plane& P) {
        std::vector<uint32_t> list = std::move(atomAc[a]);
        atomAc[a].clear();
        for (uint32_t ci : list) {
            AtomContact& c = atomContacts[ci];
            if (c.poly.empty()) continue;
            bool ab, be;
            sides(c.poly, P, params.eps, ab, be);
            if (!be) {
                atomAc[a].push_back(ci);
            } else if (!ab) {
                (c.neg == a ? c.neg : c.pos) = q;
                atomAc[q].push_back(ci);
            } else {
                splitPoly(c.poly, P, params.eps, pa, pb, nullptr);
                AtomContact neg = c;
                (neg.neg == a ? neg.neg : neg.pos) = q;
                neg.poly = pb;
                const uint32_t other = c.neg == a ? c.pos : c.neg;
                c.poly = polyArea(pa) > params.areaEps ? pa : Poly{};
                if (!c.poly.empty()) atomAc[a].push_back(ci);
                if (polyArea(pb) > params.areaEps) {
                    const uint32_t ni = static_cast<uint32_t>(atomContacts.size());
                    atomAc[q].push_back(ni);
                    atomAc[other].push_back(ni);
                    atomContacts.push_back(std::move(neg));
                }
            }
        }
    }

    // Cuts atom a of S by P (cut cutId): a keeps the positive half, a new atom the negative
    // one, and the atom's contacts follow; an atom on one side (or with a sliver within the
    // snap distance on the other) stays whole. Files the result under posSet / negSet.
    void cutAtom(uint32_t a, const Plane& P, int32_t cutId) {
        bool above = false, below = false;
        for (const RegionFace& f : atoms[a].faces) {
            bool ab, be;
            sides(f.v, P, params.eps, ab, be);
            above |= ab;
            below |= be;
        }
        if (!below || !above) {
            (below ? negSet : posSet).push_back(a);
            return;
        }
        std::vector<RegionFace> pf, nf;
        splitConvex(atoms[a].faces, P, cutId, params.eps, params.areaEps, pf, nf);
        if (nf.size() < 4 || pf.size() < 4) {
            // A sliver on one side only (within the snap distance): keep it whole.
            (nf.size() < 4 ? posSet : negSet).push_back(a);
            return;
        }
        const uint32_t q = static_cast<uint32_t>(atoms.size());
        Poly cap;
        for (const RegionFace& f : pf)
            if (f.plane == cutId) cap = f.v;
        atoms[a].faces = std::move(pf);
        atoms.push_back({std::move(nf)});
        atomTc.emplace_back();
        atomAc.emplace_back();
        splitTetContacts(a, q, P);
        splitAtomContacts(a, q, P);
        // The two halves touch across the cap (q on the negative side).
        if (polyArea(cap) > params.areaEps) {
            const uint32_t ni = static_cast<uint32_t>(atomContacts.size());
            atomContacts.push_back({q, a, cutId, std::move(cap)});
            atomAc[a].push_back(ni);
            atomAc[q].push_back(ni);
        }
        posSet.push_back(a);
        negSet.push_back(q);
    }

    // Cuts S until the pool is empty (S is convex: finished) or a cut makes progress (its
    // two sides are separated into components and queued).
    void cutSubVolume(std::vector<uint32_t> S) {
        candidatePool(S);
        for (;;) {
            if (pool.empty()) {
                finals.push_back(std::move(S));
                return;
            }
            const uint32_t best = chooseCut(S);
            const Plane P = tris[best].plane;
            const int32_t cutId = static_cast<int32_t>(cuts.size());
            cuts.push_back({P, {}});
            ++res.cuts;
            posSet.clear();
            negSet.clear();
            for (uint32_t a : S) cutAtom(a, P, cutId);
            if (posSet.empty() || negSet.empty()) {
                // No progress: what lies behind the plane is only slivers thinner than the
                // snap distance (S was left unchanged). Try the other candidates.
                ++res.rejected;
                --res.cuts;
                cuts.pop_back();
                pool.erase(std::remove(pool.begin(), pool.end(), best), pool.end());
                continue;
            }
            for (std::vector<uint32_t>* side : {&negSet, &posSet}) separate(*side);
            return;
        }
    }
};

}  // namespace

ExteriorResult cutExterior(std::vector<Atom>& atoms, std::vector<TetContact>& tetContacts,
                           std::vector<AtomContact>& atomContacts, std::vector<Cut>& cuts,
                           const std::vector<BoundaryTri>& tris, const ExteriorParams& params,
                           SplitMix& rng) {
    ExteriorCutter cutter(atoms, tetContacts, atomContacts, cuts, tris, params, rng);
    {
        std::vector<uint32_t> all(atoms.size());
        std::iota(all.begin(), all.end(), 0u);
        cutter.separate(all);
    }
    while (!cutter.work.empty()) {
        std::vector<uint32_t> S = std::move(cutter.work.back());
        cutter.work.pop_back();
        cutter.cutSubVolume(std::move(S));
    }
    ExteriorResult& res = cutter.res;
    res.cellOf.assign(atoms.size(), kNone);
    for (uint32_t c = 0; c < cutter.finals.size(); ++c)
        for (uint32_t a : cutter.finals[c]) res.cellOf[a] = c;
    res.cells = cutter.finals.size();
    res.atomsAfter = atoms.size();
    return res;
}

}  // namespace tetrast::sort::cvx
