#include "sort/checker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <limits>
#include <mutex>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"

namespace tetrast::sort {

namespace {

struct Segment {
    double mid, t0, t1;
    uint32_t tet;
};

// Counts pairs i < j with a[i] > a[j]; sorts `a` (tmp is scratch of the same size).
uint64_t countInversions(std::vector<int64_t>& a, std::vector<int64_t>& tmp, size_t lo, size_t hi) {
    if (hi - lo < 2) return 0;
    const size_t mid = lo + (hi - lo) / 2;
    uint64_t inv = countInversions(a, tmp, lo, mid) + countInversions(a, tmp, mid, hi);
    size_t i = lo, j = mid, k = lo;
    while (i < mid && j < hi) {
        if (a[j] < a[i]) {
            inv += mid - i;
            tmp[k++] = a[j++];
        } else {
            tmp[k++] = a[i++];
        }
    }
    while (i < mid) tmp[k++] = a[i++];
    while (j < hi) tmp[k++] = a[j++];
    std::copy(tmp.begin() + static_cast<std::ptrdiff_t>(lo),
              tmp.begin() + static_cast<std::ptrdiff_t>(hi),
              a.begin() + static_cast<std::ptrdiff_t>(lo));
    return inv;
}

// Ray/tet clipping by the four face half-spaces. Returns false when the ray misses or the
// segment is shorter than minLen.
bool clipRay(const glm::dvec3 (&p)[4], const Ray& ray, double minLen, double& t0, double& t1) {
    static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    t0 = ray.tNear;
    t1 = std::numeric_limits<double>::infinity();
    for (int f = 0; f < 4; ++f) {
        const glm::dvec3& a = p[kFace[f][0]];
        glm::dvec3 n = glm::cross(p[kFace[f][1]] - a, p[kFace[f][2]] - a);
        if (glm::dot(n, p[f] - a) > 0.0) n = -n;  // outward
        const double denom = glm::dot(n, ray.dir);
        const double num = glm::dot(n, a - ray.origin);  // inside: n·(x − a) <= 0
        if (denom == 0.0) {
            // Parallel to the face: inside only strictly behind it (a ray lying in a shared
            // face belongs to neither tet; it would cross both at once).
            if (num <= 0.0) return false;
            continue;
        }
        const double t = num / denom;
        if (denom > 0.0)
            t1 = std::min(t1, t);
        else
            t0 = std::max(t0, t);
        if (t1 - t0 <= minLen) return false;
    }
    return t1 - t0 > minLen;
}

// pos[t] = draw position of tet t (0 = drawn first = farthest); `order` must be a
// permutation of [0, n).
std::vector<int64_t> drawPositions(std::span<const uint32_t> order, size_t n) {
    if (order.size() != n)
        throw InputError(
            fmt::format("sort check: order has {} entries, the mesh has {} tets", order.size(), n));
    std::vector<int64_t> pos(n, -1);
    for (size_t i = 0; i < n; ++i) {
        const uint32_t t = order[i];
        if (t >= n)
            throw InputError(FileLoc{"order", std::nullopt, static_cast<int64_t>(i), "entry"},
                             fmt::format("tet index {} out of range [0, {})", t, n));
        if (pos[t] >= 0)
            throw InputError(FileLoc{"order", std::nullopt, static_cast<int64_t>(i), "entry"},
                             fmt::format("tet {} appears twice (first at entry {})", t, pos[t]));
        pos[t] = static_cast<int64_t>(i);
    }
    return pos;
}

// The sub-grid of pixels whose centre rays are shot: every k-th pixel, na × nb rays.
struct RayGrid {
    size_t W, H, k, na, nb;
    size_t pixelOf(size_t a, size_t lim) const { return std::min(lim - 1, a * k + k / 2); }
    size_t rays() const { return na * nb; }
};

RayGrid rayGrid(const Camera& camera, size_t rays) {
    RayGrid g;
    g.W = static_cast<size_t>(camera.width);
    g.H = static_cast<size_t>(camera.height);
    const size_t wanted = std::max<size_t>(1, rays);
    g.k = static_cast<size_t>(
        std::floor(std::sqrt(static_cast<double>(g.W * g.H) / static_cast<double>(wanted))));
    g.k = std::max<size_t>(1, g.k);
    g.na = std::max<size_t>(1, g.W / g.k);
    g.nb = std::max<size_t>(1, g.H / g.k);
    return g;
}

// The tets binned to the sampled rays their projected bounding box covers (CSR: the tets of
// ray i are list[count[i] .. count[i + 1])), and the tets crossing the eye plane
// (perspective), which every ray tests.
struct RayBins {
    std::vector<uint32_t> count, list, everywhere;
};

RayBins binTets(const TetMesh& mesh, const Camera& camera, const RayGrid& grid, double diag) {
    // Camera basis, as Camera::ray builds it.
    const glm::dvec3 f = camera.viewDir();
    const glm::dvec3 r = glm::normalize(glm::cross(f, camera.up));
    const glm::dvec3 u = glm::cross(r, f);
    const bool persp = camera.projection == Projection::Perspective;
    const double th = std::tan(glm::radians(camera.fovYDeg) * 0.5);
    const double hh = camera.orthoHeight * 0.5, hw = hh * camera.aspect();
    const size_t n = mesh.tetCount(), W = grid.W, H = grid.H, k = grid.k, na = grid.na,
                 nb = grid.nb;
    RayBins bins;
    std::vector<uint32_t>& count = bins.count;
    count.assign(grid.rays() + 1, 0);
    struct Box {
        int64_t a0, a1, b0, b1;
    };
    std::vector<Box> box(n);
    const double margin = 1e-3;
    for (size_t t = 0; t < n; ++t) {
        double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
        bool spans = false;
        for (uint32_t v : mesh.tets[t]) {
            const glm::dvec3 q = mesh.position(v) - camera.eye;
            double nx, ny;
            if (persp) {
                const double zf = glm::dot(q, f);
                if (zf <= 1e-12 * diag) {
                    spans = true;
                    break;
                }
                nx = glm::dot(q, r) / (zf * th * camera.aspect());
                ny = glm::dot(q, u) / (zf * th);
            } else {
                nx = glm::dot(q, r) / hw;
                ny = glm::dot(q, u) / hh;
            }
            const double px = (nx + 1.0) * 0.5 * static_cast<double>(W);
            const double py = (1.0 - ny) * 0.5 * static_cast<double>(H);
            x0 = std::min(x0, px);
            x1 = std::max(x1, px);
            y0 = std::min(y0, py);
            y1 = std::max(y1, py);
        }
        if (spans) {
            bins.everywhere.push_back(static_cast<uint32_t>(t));
            box[t] = {1, 0, 1, 0};
            continue;
        }
        // Sample a sits at pixel centre a·k + k/2 + ½.
        auto lo = [&](double p) {
            return static_cast<int64_t>(std::ceil((p - margin - 0.5 - static_cast<double>(k / 2)) /
                                                  static_cast<double>(k)));
        };
        auto hi = [&](double p) {
            return static_cast<int64_t>(std::floor((p + margin - 0.5 - static_cast<double>(k / 2)) /
                                                   static_cast<double>(k)));
        };
        Box b{std::max<int64_t>(0, lo(x0)), std::min<int64_t>(static_cast<int64_t>(na) - 1, hi(x1)),
              std::max<int64_t>(0, lo(y0)),
              std::min<int64_t>(static_cast<int64_t>(nb) - 1, hi(y1))};
        box[t] = b;
        for (int64_t bj = b.b0; bj <= b.b1; ++bj)
            for (int64_t ai = b.a0; ai <= b.a1; ++ai)
                ++count[static_cast<size_t>(bj) * na + static_cast<size_t>(ai) + 1];
    }
    for (size_t i = 0; i < grid.rays(); ++i) count[i + 1] += count[i];
    bins.list.resize(count.back());
    std::vector<uint32_t> fill(count.begin(), count.end() - 1);
    for (size_t t = 0; t < n; ++t) {
        const Box& b = box[t];
        for (int64_t bj = b.b0; bj <= b.b1; ++bj)
            for (int64_t ai = b.a0; ai <= b.a1; ++ai)
                bins.list[fill[static_cast<size_t>(bj) * na + static_cast<size_t>(ai)]++] =
                    static_cast<uint32_t>(t);
    }
    return bins;
}

// Per-thread scratch of the ray checks.
struct RayScratch {
    std::vector<Segment> seg;
    std::vector<int64_t> seq, tmp;
};

// Checks the order along the segments of one ray (scratch.seg, unsorted) into `part`.
void checkRaySegments(std::span<const int64_t> pos, const CheckOptions& opt, double minLen,
                      RayScratch& scratch, CheckResult& part) {
    std::vector<Segment>& seg = scratch.seg;
    std::vector<int64_t>& seq = scratch.seq;
    std::vector<int64_t>& tmp = scratch.tmp;
    if (seg.empty()) return;
    ++part.raysHit;
    part.tetsOnRays += seg.size();
    part.maxTetsOnRay = std::max(part.maxTetsOnRay, seg.size());
    if (seg.size() < 2) return;
    ++part.raysChecked;
    std::sort(seg.begin(), seg.end(), [](const Segment& x, const Segment& y) {
        return x.mid < y.mid || (x.mid == y.mid && x.tet < y.tet);
    });
    // In a valid mesh the segments along a ray are disjoint; overlapping ones mean
    // the ray runs inside a face (or the mesh overlaps itself): no order exists.
    bool overlap = false;
    for (size_t i = 1; i < seg.size() && !overlap; ++i)
        overlap = seg[i].t0 < seg[i - 1].t1 - minLen;
    if (overlap) {
        --part.raysChecked;
        ++part.raysDegenerate;
        return;
    }
    // Front to back, draw positions must decrease; a pair i < j with
    // pos[i] < pos[j] draws the front cell first. Negate to count inversions.
    seq.resize(seg.size());
    tmp.resize(seg.size());
    for (size_t i = 0; i < seg.size(); ++i) seq[i] = -pos[seg[i].tet];
    const uint64_t inv = countInversions(seq, tmp, 0, seq.size());
    part.pairsChecked += seg.size() * (seg.size() - 1) / 2;
    part.invertedPairs += inv;
    if (inv > 0) ++part.raysWithViolations;
    uint64_t invOut = inv;
    if (!opt.cycleTets.empty() && inv > 0) {
        seq.clear();
        for (const Segment& sg : seg)
            if (!opt.cycleTets[sg.tet]) seq.push_back(-pos[sg.tet]);
        invOut = countInversions(seq, tmp, 0, seq.size());
    }
    part.invertedPairsOutsideCycles += invOut;
    if (invOut > 0) ++part.raysWithViolationsOutsideCycles;
}

void addCounts(CheckResult& total, const CheckResult& part) {
    total.raysHit += part.raysHit;
    total.raysChecked += part.raysChecked;
    total.raysDegenerate += part.raysDegenerate;
    total.raysWithViolations += part.raysWithViolations;
    total.pairsChecked += part.pairsChecked;
    total.invertedPairs += part.invertedPairs;
    total.raysWithViolationsOutsideCycles += part.raysWithViolationsOutsideCycles;
    total.invertedPairsOutsideCycles += part.invertedPairsOutsideCycles;
    total.tetsOnRays += part.tetsOnRays;
    total.maxTetsOnRay = std::max(total.maxTetsOnRay, part.maxTetsOnRay);
}

}  // namespace

CheckResult checkOrder(const TetMesh& mesh, const Camera& camera, std::span<const uint32_t> order,
                       const CheckOptions& opt) {
    const auto start = std::chrono::steady_clock::now();
    const size_t n = mesh.tetCount();
    const std::vector<int64_t> pos = drawPositions(order, n);
    if (!opt.cycleTets.empty() && opt.cycleTets.size() != n)
        throw InputError(fmt::format("sort check: cycle mask has {} entries, the mesh has {} tets",
                                     opt.cycleTets.size(), n));
    camera.validate("sort check camera");
    const RayGrid grid = rayGrid(camera, opt.rays);
    const Bounds3 bb = mesh.bounds();
    const double diag = bb.valid() ? glm::length(bb.extent()) : 1.0;
    const double minLen = opt.minSegment * diag;
    const RayBins bins = binTets(mesh, camera, grid, diag);

    CheckResult total;
    total.raysCast = grid.rays();
    std::mutex m;
    size_t raysDone = 0;  // under m
    parallelFor(grid.rays(), 64, [&](size_t begin, size_t end) {
        CheckResult part;
        RayScratch scratch;
        glm::dvec3 p[4];
        auto test = [&](uint32_t t, const Ray& ray) {
            for (int c = 0; c < 4; ++c) p[c] = mesh.position(mesh.tets[t][static_cast<size_t>(c)]);
            double t0, t1;
            if (clipRay(p, ray, minLen, t0, t1))
                scratch.seg.push_back({0.5 * (t0 + t1), t0, t1, t});
        };
        for (size_t ri = begin; ri < end; ++ri) {
            const size_t a = ri % grid.na, b = ri / grid.na;
            const Ray ray = camera.ray(static_cast<double>(grid.pixelOf(a, grid.W)) + 0.5,
                                       static_cast<double>(grid.pixelOf(b, grid.H)) + 0.5);
            scratch.seg.clear();
            for (uint32_t i = bins.count[ri]; i < bins.count[ri + 1]; ++i) test(bins.list[i], ray);
            for (uint32_t t : bins.everywhere) test(t, ray);
            checkRaySegments(pos, opt, minLen, scratch, part);
        }
        std::lock_guard lock(m);
        addCounts(total, part);
        raysDone += end - begin;
        if (opt.onProgress) opt.onProgress(raysDone, grid.rays());
    });
    total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return total;
}

}  // namespace tetrast::sort
