// Embree boundary-face scene + exact tet walk (see tracer.h for the robustness scheme).
// Embree use follows the tutorials: `minimal` for device/scene setup, `user_geometry` and
// `next_hit` for a callback that collects every crossing without ever reporting a hit, so
// traversal visits every boundary face whose box the ray passes.
#include "reference/tracer.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <mutex>
#include <span>
#include <string>

#include "core/error.h"

namespace tetrast::reference {

namespace detail {

namespace {
// Error-free transformations (Dekker / Knuth; Shewchuk 1997). No FMA needed.
inline void twoSum(double a, double b, double& x, double& y) {
    x = a + b;
    const double bv = x - a;
    const double av = x - bv;
    y = (a - av) + (b - bv);
}
inline void split(double a, double& hi, double& lo) {
    const double c = 134217729.0 * a;  // 2^27 + 1
    const double big = c - a;
    hi = c - big;
    lo = a - hi;
}
inline void twoProduct(double a, double b, double& x, double& y) {
    x = a * b;
    double ah, al, bh, bl;
    split(a, ah, al);
    split(b, bh, bl);
    const double e1 = x - ah * bh;
    const double e2 = e1 - al * bh;
    const double e3 = e2 - ah * bl;
    y = al * bl - e3;
}
// h = e + b for a non-overlapping expansion e (increasing magnitude); h has n + 1 parts.
inline int growExpansion(const double* e, int n, double b, double* h) {
    double q = b;
    for (int i = 0; i < n; ++i) {
        double sum, err;
        twoSum(q, e[i], sum, err);
        h[i] = err;
        q = sum;
    }
    h[n] = q;
    return n + 1;
}
}  // namespace

int orientSignExact(double ax, double ay, double bx, double by) {
    const double l = ax * by, r = ay * bx;
    const double det = l - r;
    // Shewchuk's ccwerrboundA = (3 + 16ε)ε with ε = 2^-53.
    const double bound = 3.3306690738754716e-16 * (std::fabs(l) + std::fabs(r));
    if (det > bound) return 1;
    if (-det > bound) return -1;
    double p1, e1, p2, e2;
    twoProduct(ax, by, p1, e1);
    twoProduct(ay, bx, p2, e2);
    double a[2] = {e1, p1};
    double b[3], c[4];
    growExpansion(a, 2, -e2, b);
    growExpansion(b, 3, -p2, c);
    for (int i = 3; i >= 0; --i)
        if (c[i] != 0.0) return c[i] > 0.0 ? 1 : -1;
    return 0;
}

int edgeSign(double ax, double ay, double bx, double by) {
    const int s = orientSignExact(ax, ay, bx, by);
    if (s != 0) return s;
    // q → q + (δ, δ²): orient gains −(b.y − a.y)·δ + (b.x − a.x)·δ².
    if (ay != by) return ay > by ? 1 : -1;
    if (ax != bx) return bx > ax ? 1 : -1;
    return 0;
}

}  // namespace detail

namespace {

// Per-ray projection frame: U, V, d right-handed (U × V = d).
struct Frame {
    glm::dvec3 o, d, u, v;
};

Frame makeFrame(const glm::dvec3& o, const glm::dvec3& d) {
    Frame f{o, d, {}, {}};
    const glm::dvec3 a =
        std::fabs(d.x) <= std::fabs(d.y) && std::fabs(d.x) <= std::fabs(d.z)
            ? glm::dvec3(1, 0, 0)
            : (std::fabs(d.y) <= std::fabs(d.z) ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1));
    f.u = glm::normalize(glm::cross(d, a));
    f.v = glm::cross(d, f.u);
    return f;
}

struct Proj {
    double x, y, z;  // projected coordinates and depth along the ray
};

inline Proj project(const Frame& f, const TetMesh& m, uint32_t v) {
    const glm::dvec3 r{m.x[v] - f.o.x, m.y[v] - f.o.y, m.z[v] - f.o.z};
    return {r.x * f.u.x + r.y * f.u.y + r.z * f.u.z, r.x * f.v.x + r.y * f.v.y + r.z * f.v.z,
            r.x * f.d.x + r.y * f.d.y + r.z * f.d.z};
}

inline double orientValue(const Proj& a, const Proj& b) { return a.x * b.y - a.y * b.x; }

// A face crossing: ray parameter, scalar and gradient at the crossing point.
struct Crossing {
    double t, s;
    glm::dvec3 g;
};

struct Entry {
    double t;
    uint32_t tet;
    uint8_t face;
    double s;
    glm::dvec3 g;
};

// Barycentric crossing of face (a, b, c) given its directed-edge orient values oAB, oBC, oCA
// and the crossing direction sign (+1 exit, −1 entry).
inline Crossing crossAt(const Proj& pa, const Proj& pb, const Proj& pc, double sa, double sb,
                        double sc, const glm::dvec3& ga, const glm::dvec3& gb, const glm::dvec3& gc,
                        double oAB, double oBC, double oCA, double dir) {
    double la = std::max(0.0, oBC * dir), lb = std::max(0.0, oCA * dir),
           lc = std::max(0.0, oAB * dir);
    const double sum = la + lb + lc;
    if (sum > 0.0) {
        la /= sum;
        lb /= sum;
        lc /= sum;
    } else {
        la = lb = lc = 1.0 / 3.0;
    }
    return {la * pa.z + lb * pb.z + lc * pc.z, la * sa + lb * sb + lc * sc,
            la * ga + lb * gb + lc * gc};
}

// Local edge index of (i, j), i != j, and whether (i, j) is the stored direction (i < j).
constexpr int kEdgeIndex[4][4] = {{-1, 0, 1, 2}, {0, -1, 3, 4}, {1, 3, -1, 5}, {2, 4, 5, -1}};
constexpr int kEdgeA[6] = {0, 0, 0, 1, 1, 2};
constexpr int kEdgeB[6] = {1, 2, 3, 2, 3, 3};

// One walk from a boundary entry: its entry and exit t and its segments out[begin, end).
struct Walk {
    double tIn, tOut;
    size_t begin, end;
};

// The segment of tet `tet` between crossings in and outX, clipped to [tMin, tMax] (scalar
// and gradient interpolated linearly at a clipped end).
inline Segment clippedSegment(const Crossing& in, const Crossing& outX, uint32_t tet, double tMin,
                              double tMax) {
    Segment sgm{in.t, outX.t, in.s, outX.s, tet, in.g, outX.g};
    const double len = outX.t - in.t;
    if (in.t < tMin) {
        const double w = (tMin - in.t) / len;
        sgm.t0 = tMin;
        sgm.s0 = in.s + (outX.s - in.s) * w;
        sgm.g0 = in.g + (outX.g - in.g) * w;
    }
    if (outX.t > tMax) {
        const double w = (tMax - in.t) / len;
        sgm.t1 = tMax;
        sgm.s1 = in.s + (outX.s - in.s) * w;
        sgm.g1 = in.g + (outX.g - in.g) * w;
    }
    return sgm;
}

// The line against the mesh box enlarged by `margin` (slab test): [ta, tb]; false when it
// misses the box or [tMin, tMax].
bool boxSpan(const Bounds3& bounds, double margin, const glm::dvec3& origin, const glm::dvec3& dir,
             double tMin, double tMax, double& ta, double& tb) {
    ta = -std::numeric_limits<double>::infinity();
    tb = -ta;
    for (int k = 0; k < 3; ++k) {
        const double lo = bounds.lo[k] - margin, hi = bounds.hi[k] + margin;
        if (dir[k] == 0.0) {
            if (origin[k] < lo || origin[k] > hi) return false;
            continue;
        }
        double t0 = (lo - origin[k]) / dir[k], t1 = (hi - origin[k]) / dir[k];
        if (t0 > t1) std::swap(t0, t1);
        ta = std::max(ta, t0);
        tb = std::min(tb, t1);
    }
    return tb > ta && !(ta >= tMax) && !(tb <= tMin);
}

// Orders the walks' segments in out[outStart, end) by (entry t, exit t) of their walks: a
// line through a boundary vertex or edge may graze one tet (zero length) and enter another
// at the same t.
void orderWalks(std::vector<Walk>& walks, std::vector<Segment>& out, size_t outStart) {
    auto before = [](const Walk& x, const Walk& y) {
        return x.tIn != y.tIn ? x.tIn < y.tIn : x.tOut < y.tOut;
    };
    if (std::is_sorted(walks.begin(), walks.end(), before)) return;
    std::stable_sort(walks.begin(), walks.end(), before);
    std::vector<Segment> sorted;
    sorted.reserve(out.size() - outStart);
    for (const Walk& w : walks)
        sorted.insert(sorted.end(), out.begin() + static_cast<std::ptrdiff_t>(w.begin),
                      out.begin() + static_cast<std::ptrdiff_t>(w.end));
    std::copy(sorted.begin(), sorted.end(), out.begin() + static_cast<std::ptrdiff_t>(outStart));
}

}  // namespace

struct Tracer::Embree {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::mutex errorMutex;
    std::string error;
    ~Embree() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

struct TracerAccess {
    struct Context {
        RTCIntersectContext base;
        const Tracer* tracer;
        const Frame* frame;
        std::vector<Entry>* entries;
    };

    static void bounds(const RTCBoundsFunctionArguments* args) {
        const Tracer* self = static_cast<const Tracer*>(args->geometryUserPtr);
        const auto vs = boundaryFaceVertices(self->mesh_, self->topo_.boundary[args->primID]);
        glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
        for (uint32_t v : vs) {
            lo = glm::min(lo, self->mesh_.position(v));
            hi = glm::max(hi, self->mesh_.position(v));
        }
        // Conservative float box: the Embree ray is a float copy of the double line.
        const double margin = self->boxMargin_;
        RTCBounds* b = args->bounds_o;
        b->lower_x = std::nextafter(static_cast<float>(lo.x - margin), -INFINITY);
        b->lower_y = std::nextafter(static_cast<float>(lo.y - margin), -INFINITY);
        b->lower_z = std::nextafter(static_cast<float>(lo.z - margin), -INFINITY);
        b->upper_x = std::nextafter(static_cast<float>(hi.x + margin), INFINITY);
        b->upper_y = std::nextafter(static_cast<float>(hi.y + margin), INFINITY);
        b->upper_z = std::nextafter(static_cast<float>(hi.z + margin), INFINITY);
    }

    // Never reports a hit: records entries with the exact predicate and lets traversal go on.
    static void intersect(const RTCIntersectFunctionNArguments* args) {
        if (args->N != 1 || !args->valid[0]) return;
        const Context* ctx = reinterpret_cast<const Context*>(args->context);
        const Tracer& tr = *ctx->tracer;
        const BoundaryFace bf = tr.topo_.boundary[args->primID];
        const Tet& tet = tr.mesh_.tets[bf.tet];
        const auto& lf = kTetFace[bf.face];
        const uint32_t a = tet[static_cast<size_t>(lf[0])], b = tet[static_cast<size_t>(lf[1])],
                       c = tet[static_cast<size_t>(lf[2])];
        const Proj pa = project(*ctx->frame, tr.mesh_, a), pb = project(*ctx->frame, tr.mesh_, b),
                   pc = project(*ctx->frame, tr.mesh_, c);
        if (detail::edgeSign(pa.x, pa.y, pb.x, pb.y) >= 0) return;
        if (detail::edgeSign(pb.x, pb.y, pc.x, pc.y) >= 0) return;
        if (detail::edgeSign(pc.x, pc.y, pa.x, pa.y) >= 0) return;
        const auto sc = tr.mesh_.scalar();
        const glm::dvec3 zero(0.0);
        const bool grad = !tr.vertexGradient_.empty();
        const Crossing x =
            crossAt(pa, pb, pc, sc[a], sc[b], sc[c], grad ? tr.vertexGradient_[a] : zero,
                    grad ? tr.vertexGradient_[b] : zero, grad ? tr.vertexGradient_[c] : zero,
                    orientValue(pa, pb), orientValue(pb, pc), orientValue(pc, pa), -1.0);
        ctx->entries->push_back({x.t, bf.tet, bf.face, x.s, x.g});
    }

    static void occluded(const RTCOccludedFunctionNArguments*) {}

    // Every boundary entry of the line within [ta, tb] (the part in the mesh box), from one
    // Embree traversal whose callback records them; sorted by t (ties by tet, face), each
    // (tet, face) once.
    static void findEntries(const Tracer& tr, const Frame& frame, const glm::dvec3& origin,
                            const glm::dvec3& dir, double ta, double tb, double margin,
                            std::vector<Entry>& entries) {
        entries.clear();
        Context ctx;
        rtcInitIntersectContext(&ctx.base);
        ctx.tracer = &tr;
        ctx.frame = &frame;
        ctx.entries = &entries;
        RTCRayHit rh;
        const glm::dvec3 o = origin + dir * ta;
        rh.ray.org_x = static_cast<float>(o.x);
        rh.ray.org_y = static_cast<float>(o.y);
        rh.ray.org_z = static_cast<float>(o.z);
        rh.ray.dir_x = static_cast<float>(dir.x);
        rh.ray.dir_y = static_cast<float>(dir.y);
        rh.ray.dir_z = static_cast<float>(dir.z);
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = static_cast<float>((tb - ta) * (1.0 + 1e-6) + margin);
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.time = 0.0f;
        rh.ray.flags = 0;
        rh.ray.id = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(tr.embree_->scene, &ctx.base, &rh);
        std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) {
            return x.t != y.t ? x.t < y.t : (x.tet != y.tet ? x.tet < y.tet : x.face < y.face);
        });
        entries.erase(std::unique(entries.begin(), entries.end(),
                                  [](const Entry& x, const Entry& y) {
                                      return x.tet == y.tet && x.face == y.face;
                                  }),
                      entries.end());
    }

    // The face through which the line leaves tet `tet` entered through `inFace` (the one
    // whose three directed edges have positive sign), and the crossing there; -1 when there
    // is none.
    static int exitFace(const Tracer& tr, const Frame& frame, std::span<const double> sc,
                        uint32_t tet, int inFace, Crossing& outX) {
        const Tet& tv = tr.mesh_.tets[tet];
        Proj p[4];
        for (int i = 0; i < 4; ++i) p[i] = project(frame, tr.mesh_, tv[static_cast<size_t>(i)]);
        double ov[6];
        int sg[6];
        for (int k = 0; k < 6; ++k) {
            const Proj& a = p[kEdgeA[k]];
            const Proj& b = p[kEdgeB[k]];
            ov[k] = orientValue(a, b);
            sg[k] = detail::edgeSign(a.x, a.y, b.x, b.y);
        }
        auto dirSign = [&](int i, int j) {
            const int k = kEdgeIndex[i][j];
            return i < j ? sg[k] : -sg[k];
        };
        auto dirValue = [&](int i, int j) {
            const int k = kEdgeIndex[i][j];
            return i < j ? ov[k] : -ov[k];
        };
        int exit = -1;
        for (int f = 0; f < 4; ++f) {
            if (f == inFace) continue;
            const auto& lf = kTetFace[static_cast<size_t>(f)];
            if (dirSign(lf[0], lf[1]) > 0 && dirSign(lf[1], lf[2]) > 0 &&
                dirSign(lf[2], lf[0]) > 0) {
                exit = f;
                break;
            }
        }
        if (exit < 0) return -1;
        const bool grad = !tr.vertexGradient_.empty();
        const glm::dvec3 zero(0.0);
        const auto& lf = kTetFace[static_cast<size_t>(exit)];
        const uint32_t va = tv[static_cast<size_t>(lf[0])], vb = tv[static_cast<size_t>(lf[1])],
                       vc = tv[static_cast<size_t>(lf[2])];
        outX = crossAt(p[lf[0]], p[lf[1]], p[lf[2]], sc[va], sc[vb], sc[vc],
                       grad ? tr.vertexGradient_[va] : zero, grad ? tr.vertexGradient_[vb] : zero,
                       grad ? tr.vertexGradient_[vc] : zero, dirValue(lf[0], lf[1]),
                       dirValue(lf[1], lf[2]), dirValue(lf[2], lf[0]), 1.0);
        return exit;
    }

    // Walks from boundary entry e tet to tet until the line leaves the mesh or passes tMax,
    // appending the segments clipped to [tMin, tMax]; records the walk's extent in `walk`.
    static void walkFrom(const Tracer& tr, const Frame& frame, const Entry& e, double tMin,
                         double tMax, std::vector<Segment>& out, TraceStats& stats, Walk& walk) {
        const size_t stepLimit = tr.mesh_.tetCount() + 1;
        const std::span<const double> sc = tr.mesh_.scalar();
        uint32_t tet = e.tet;
        int inFace = e.face;
        Crossing in{e.t, e.s, e.g};
        for (size_t step = 0;; ++step) {
            if (step >= stepLimit) {
                ++stats.walkFailures;
                break;
            }
            ++stats.steps;
            Crossing outX;
            const int exit = exitFace(tr, frame, sc, tet, inFace, outX);
            if (exit < 0) {
                ++stats.walkFailures;
                break;
            }
            if (outX.t < in.t) outX.t = in.t;  // rounding on near-degenerate faces
            walk.tOut = outX.t;
            if (outX.t > tMin && in.t < tMax)
                out.push_back(clippedSegment(in, outX, tet, tMin, tMax));
            if (outX.t >= tMax) break;
            const uint32_t next = tr.topo_.neighbor[tet][static_cast<size_t>(exit)];
            if (next == kNoTet) break;  // left the mesh
            int back = -1;
            for (int f = 0; f < 4; ++f)
                if (tr.topo_.neighbor[next][static_cast<size_t>(f)] == tet) back = f;
            TETRAST_CHECK(back >= 0);
            tet = next;
            inFace = back;
            in = outX;
        }
        walk.end = out.size();
    }

    static void error(void* user, RTCError code, const char* str) {
        auto* e = static_cast<Tracer::Embree*>(user);
        std::lock_guard lock(e->errorMutex);
        if (e->error.empty())
            e->error = fmt::format("Embree error {}: {}", static_cast<int>(code), str ? str : "");
    }
};

Tracer::Tracer(const TetMesh& mesh, const TracerOptions& opt) : mesh_(mesh) {
    if (mesh.tetCount() == 0) throw InputError("reference: the mesh has no tetrahedra");
    if (!mesh.hasScalar()) throw InputError("reference: the mesh has no scalar field to render");
    for (size_t t = 0; t < mesh.tetCount(); ++t) {
        for (uint32_t v : mesh.tets[t])
            if (v >= mesh.vertexCount())
                throw InputError(FileLoc::elem("", "tet", static_cast<int64_t>(t)),
                                 fmt::format("vertex index {} out of range (mesh has {} vertices)",
                                             v, mesh.vertexCount()));
        const double vol = mesh.signedVolume(t);
        if (!(vol > 0.0))
            throw InputError(FileLoc::elem("", "tet", static_cast<int64_t>(t)),
                             fmt::format("signed volume {} is not positive (vertices {}, {}, {}, "
                                         "{}); the reference needs positively oriented tets",
                                         vol, mesh.tets[t][0], mesh.tets[t][1], mesh.tets[t][2],
                                         mesh.tets[t][3]));
    }
    topo_ = buildTopology(mesh);
    bounds_ = mesh.bounds();
    // Float boxes and the float Embree ray are within a few ulps of the double geometry:
    // enlarge by much more than that, relative to the size and to the distance from 0.
    const double maxAbs =
        std::max({std::fabs(bounds_.lo.x), std::fabs(bounds_.lo.y), std::fabs(bounds_.lo.z),
                  std::fabs(bounds_.hi.x), std::fabs(bounds_.hi.y), std::fabs(bounds_.hi.z)});
    boxMargin_ = 1e-5 * glm::length(bounds_.extent()) + 1e-5 * maxAbs + 1e-30;

    if (opt.vertexGradients) {
        std::vector<glm::dvec3> sum(mesh.vertexCount(), glm::dvec3(0.0));
        for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
            const double w = mesh.signedVolume(t);
            const glm::dvec3 g = tetGradient(t);
            for (uint32_t v : mesh.tets[t]) sum[v] += w * g;
        }
        vertexGradient_.resize(mesh.vertexCount());
        for (size_t v = 0; v < sum.size(); ++v) {
            const double l = glm::length(sum[v]);
            vertexGradient_[v] = l > 0.0 ? sum[v] / l : glm::dvec3(0.0);
        }
    }

    embree_ = std::make_unique<Embree>();
    embree_->device = rtcNewDevice(nullptr);
    if (!embree_->device)
        throw Error(fmt::format("Embree: rtcNewDevice failed (error {})",
                                static_cast<int>(rtcGetDeviceError(nullptr))));
    rtcSetDeviceErrorFunction(embree_->device, &TracerAccess::error, embree_.get());
    embree_->scene = rtcNewScene(embree_->device);
    rtcSetSceneBuildQuality(embree_->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(embree_->scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geom = rtcNewGeometry(embree_->device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(topo_.boundary.size()));
    rtcSetGeometryUserData(geom, this);
    rtcSetGeometryBoundsFunction(geom, &TracerAccess::bounds, this);
    rtcSetGeometryIntersectFunction(geom, &TracerAccess::intersect);
    rtcSetGeometryOccludedFunction(geom, &TracerAccess::occluded);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(embree_->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(embree_->scene);
    if (!embree_->error.empty()) throw Error(embree_->error);
}

Tracer::~Tracer() = default;

glm::dvec3 Tracer::tetGradient(uint32_t t) const {
    const Tet& v = mesh_.tets[t];
    const auto sc = mesh_.scalar();
    const glm::dvec3 p0 = mesh_.position(v[0]);
    const glm::dvec3 e1 = mesh_.position(v[1]) - p0, e2 = mesh_.position(v[2]) - p0,
                     e3 = mesh_.position(v[3]) - p0;
    const double d1 = sc[v[1]] - sc[v[0]], d2 = sc[v[2]] - sc[v[0]], d3 = sc[v[3]] - sc[v[0]];
    const double det = glm::dot(e1, glm::cross(e2, e3));
    return (d1 * glm::cross(e2, e3) + d2 * glm::cross(e3, e1) + d3 * glm::cross(e1, e2)) / det;
}

// The line against the mesh box → its boundary entries (Embree) → a walk from each entry →
// the walks in (entry t, exit t) order.
void Tracer::trace(const glm::dvec3& origin, const glm::dvec3& dir, double tMin, double tMax,
                   std::vector<Segment>& out, TraceStats& stats) const {
    if (!(tMax > tMin)) return;
    const double diag = glm::length(bounds_.extent());
    const double margin = 1e-4 * diag + 10.0 * boxMargin_;
    double ta, tb;
    if (!boxSpan(bounds_, margin, origin, dir, tMin, tMax, ta, tb)) return;
    const Frame frame = makeFrame(origin, dir);
    thread_local std::vector<Entry> entries;  // scratch, no allocation per ray
    TracerAccess::findEntries(*this, frame, origin, dir, ta, tb, margin, entries);
    stats.entries += entries.size();
    thread_local std::vector<Walk> walks;
    walks.clear();
    const size_t outStart = out.size();
    for (const Entry& e : entries) {
        if (e.t >= tMax) break;
        walks.push_back({e.t, e.t, out.size(), out.size()});
        TracerAccess::walkFrom(*this, frame, e, tMin, tMax, out, stats, walks.back());
    }
    orderWalks(walks, out, outStart);
}

}  // namespace tetrast::reference
