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

}  // namespace

CheckResult checkOrder(const TetMesh& mesh, const Camera& camera, std::span<const uint32_t> order,
                       const CheckOptions& opt) {
    const auto start = std::chrono::steady_clock::now();
    const size_t n = mesh.tetCount();
    if (order.size() != n)
        throw InputError(
            fmt::format("sort check: order has {} entries, the mesh has {} tets", order.size(), n));
    // pos[t] = draw position (0 = drawn first = farthest).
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
    if (!opt.cycleTets.empty() && opt.cycleTets.size() != n)
        throw InputError(fmt::format("sort check: cycle mask has {} entries, the mesh has {} tets",
                                     opt.cycleTets.size(), n));
    const bool mask = !opt.cycleTets.empty();
    camera.validate("sort check camera");

    // The sub-grid of pixels whose centre rays are shot.
    const size_t W = static_cast<size_t>(camera.width), H = static_cast<size_t>(camera.height);
    const size_t wanted = std::max<size_t>(1, opt.rays);
    size_t k = static_cast<size_t>(
        std::floor(std::sqrt(static_cast<double>(W * H) / static_cast<double>(wanted))));
    k = std::max<size_t>(1, k);
    const size_t na = std::max<size_t>(1, W / k), nb = std::max<size_t>(1, H / k);
    auto pixelOf = [&](size_t a, size_t lim) { return std::min(lim - 1, a * k + k / 2); };

    // Camera basis, as Camera::ray builds it.
    const glm::dvec3 f = camera.viewDir();
    const glm::dvec3 r = glm::normalize(glm::cross(f, camera.up));
    const glm::dvec3 u = glm::cross(r, f);
    const bool persp = camera.projection == Projection::Perspective;
    const double th = std::tan(glm::radians(camera.fovYDeg) * 0.5);
    const double hh = camera.orthoHeight * 0.5, hw = hh * camera.aspect();
    const Bounds3 bb = mesh.bounds();
    const double diag = bb.valid() ? glm::length(bb.extent()) : 1.0;
    const double minLen = opt.minSegment * diag;

    // Bin tets to the sampled rays their projected bounding box covers.
    const size_t nRays = na * nb;
    std::vector<uint32_t> count(nRays + 1, 0);
    std::vector<uint32_t> everywhere;  // tets crossing the eye plane (perspective)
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
            everywhere.push_back(static_cast<uint32_t>(t));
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
    for (size_t i = 0; i < nRays; ++i) count[i + 1] += count[i];
    std::vector<uint32_t> list(count.back());
    {
        std::vector<uint32_t> fill(count.begin(), count.end() - 1);
        for (size_t t = 0; t < n; ++t) {
            const Box& b = box[t];
            for (int64_t bj = b.b0; bj <= b.b1; ++bj)
                for (int64_t ai = b.a0; ai <= b.a1; ++ai)
                    list[fill[static_cast<size_t>(bj) * na + static_cast<size_t>(ai)]++] =
                        static_cast<uint32_t>(t);
        }
    }

    CheckResult total;
    total.raysCast = nRays;
    std::mutex m;
    parallelFor(nRays, 64, [&](size_t begin, size_t end) {
        CheckResult part;
        std::vector<Segment> seg;
        std::vector<int64_t> seq, tmp;
        glm::dvec3 p[4];
        auto test = [&](uint32_t t, const Ray& ray) {
            for (int c = 0; c < 4; ++c) p[c] = mesh.position(mesh.tets[t][static_cast<size_t>(c)]);
            double t0, t1;
            if (clipRay(p, ray, minLen, t0, t1)) seg.push_back({0.5 * (t0 + t1), t0, t1, t});
        };
        for (size_t ri = begin; ri < end; ++ri) {
            const size_t a = ri % na, b = ri / na;
            const Ray ray = camera.ray(static_cast<double>(pixelOf(a, W)) + 0.5,
                                       static_cast<double>(pixelOf(b, H)) + 0.5);
            seg.clear();
            for (uint32_t i = count[ri]; i < count[ri + 1]; ++i) test(list[i], ray);
            for (uint32_t t : everywhere) test(t, ray);
            if (seg.empty()) continue;
            ++part.raysHit;
            part.tetsOnRays += seg.size();
            part.maxTetsOnRay = std::max(part.maxTetsOnRay, seg.size());
            if (seg.size() < 2) continue;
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
                continue;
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
            if (mask && inv > 0) {
                seq.clear();
                for (const Segment& sg : seg)
                    if (!opt.cycleTets[sg.tet]) seq.push_back(-pos[sg.tet]);
                invOut = countInversions(seq, tmp, 0, seq.size());
            }
            part.invertedPairsOutsideCycles += invOut;
            if (invOut > 0) ++part.raysWithViolationsOutsideCycles;
        }
        std::lock_guard lock(m);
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
    });
    total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return total;
}

}  // namespace tetrast::sort
