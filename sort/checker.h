// sort::checkOrder — measures a visibility order against the true per-ray order.
// Independent of the sorters: rays through pixel centres of the camera (an even sub-grid of
// about `rays` pixels) are clipped against every tet whose projected bounding box covers
// them (brute-force ray/tet clipping by the four face planes, tets binned per ray); the
// segments along a ray, sorted by their midpoints, give its true front-to-back sequence.
// A pair of tets on one ray is inverted when the order draws the front one first; every
// pair on a ray counts (merge-sort inversion count), not only neighbours. Rays whose
// segments overlap (a ray running inside a shared face) have no true order and are skipped
// (counted as degenerate).
#pragma once

#include <cstdint>
#include <span>

#include "core/camera.h"
#include "core/progress.h"
#include "core/tet_mesh.h"

namespace tetrast::sort {

struct CheckOptions {
    size_t rays = 16384;  // about this many pixel-centre rays (an even sub-grid of pixels)
    // Segments shorter than this fraction of the bounding-box diagonal are ignored: a ray
    // grazing an edge or vertex has no meaningful order there.
    double minSegment = 1e-7;
    // Optional (empty or one entry per tet): tets whose place came from a cycle fall-back
    // (Sorter::cycleTetMask). Pairs of two tets outside it are counted separately: a graph
    // order without missing links inverts none of them (see CheckResult).
    std::span<const uint8_t> cycleTets{};
    // Called with the rays checked so far and the ray count, as chunks finish (any thread).
    ProgressCallback onProgress{};
};

struct CheckResult {
    size_t raysCast = 0;            // rays shot
    size_t raysHit = 0;             // rays crossing at least one tet
    size_t raysChecked = 0;         // rays crossing at least two tets (an order can be wrong)
    size_t raysWithViolations = 0;  // rays with at least one inverted pair
    size_t raysDegenerate = 0;      // skipped: overlapping segments (ray inside a face,
                                    // or a self-overlapping mesh)
    uint64_t pairsChecked = 0;      // pairs of tets on the same ray
    uint64_t invertedPairs = 0;     // pairs drawn front before back
    // The same counts restricted to pairs of tets that are both outside CheckOptions::
    // cycleTets (equal to the totals when it is empty). For a graph sort these must be 0:
    // the ray from the back tet to the front one crosses a chain of cells joined by faces,
    // each face an edge of the graph, so the back tet's component precedes the front one's
    // in any topological layout; what remains is attributable to the cycle fall-back.
    size_t raysWithViolationsOutsideCycles = 0;
    uint64_t invertedPairsOutsideCycles = 0;
    size_t maxTetsOnRay = 0;
    size_t tetsOnRays = 0;  // total ray/tet crossings
    double seconds = 0;
    double violationShare() const {
        return raysChecked
                   ? static_cast<double>(raysWithViolations) / static_cast<double>(raysChecked)
                   : 0.0;
    }
};

// `order` must be a back-to-front permutation of [0, tetCount); anything else is an
// InputError naming the first duplicate or missing tet.
CheckResult checkOrder(const TetMesh& mesh, const Camera& camera, std::span<const uint32_t> order,
                       const CheckOptions& options = {});

}  // namespace tetrast::sort
