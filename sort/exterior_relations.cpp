// sort::exteriorRelations (sort/cell_graph.h): the relations between boundary faces that a
// ray realises through the exterior of the mesh, by overlap of the faces' projections.
#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "sort/cell_graph.h"

namespace tetrast::sort {

namespace {

// The camera's screen coordinates: orthographic (x, y) in the view plane, perspective
// (x / z, y / z) with z the distance along the view direction.
struct Screen {
    bool persp;
    glm::dvec3 eye, f, r, u;
    explicit Screen(const Camera& c)
        : persp(c.projection == Projection::Perspective), eye(c.eye), f(c.viewDir()) {
        r = glm::normalize(glm::cross(f, c.up));
        u = glm::cross(r, f);
    }
    // False when the point is not in front of the eye (perspective).
    bool project(const glm::dvec3& p, double minZ, glm::dvec2& out) const {
        const glm::dvec3 q = p - eye;
        if (!persp) {
            out = {glm::dot(q, r), glm::dot(q, u)};
            return true;
        }
        const double z = glm::dot(q, f);
        if (!(z > minZ)) return false;
        out = {glm::dot(q, r) / z, glm::dot(q, u) / z};
        return true;
    }
    // Ray parameter where the ray through screen point s meets the plane n·x = d (the
    // ray's direction has unit length along f, so the parameter is the view depth).
    double depth(const glm::dvec2& s, const glm::dvec4& plane) const {
        const glm::dvec3 n(plane);
        if (persp) {
            const glm::dvec3 dir = f + r * s.x + u * s.y;
            return (plane.w - glm::dot(n, eye)) / glm::dot(n, dir);
        }
        const glm::dvec3 o = eye + r * s.x + u * s.y;
        return (plane.w - glm::dot(n, o)) / glm::dot(n, f);
    }
};

struct Projected {
    std::array<glm::dvec2, 3> v;  // counter-clockwise
    glm::dvec2 lo, hi;
    double area;
    uint32_t face;
    bool front;
};

double cross2(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// The intersection of two counter-clockwise triangles (Sutherland–Hodgman): its area and
// centroid; area 0 when they do not overlap.
double overlap(const Projected& a, const Projected& b, glm::dvec2& centroid) {
    std::array<glm::dvec2, 9> buf[2];
    size_t n = 3;
    std::copy(a.v.begin(), a.v.end(), buf[0].begin());
    int cur = 0;
    for (size_t e = 0; e < 3 && n > 0; ++e) {
        const glm::dvec2 p0 = b.v[e], p1 = b.v[(e + 1) % 3];
        const auto& in = buf[cur];
        auto& out = buf[1 - cur];
        size_t m = 0;
        for (size_t i = 0; i < n; ++i) {
            const glm::dvec2 s = in[i], t = in[(i + 1) % n];
            const double ds = cross2(p0, p1, s), dt = cross2(p0, p1, t);
            if (ds >= 0) out[m++] = s;
            if ((ds >= 0) != (dt >= 0) && m < out.size()) out[m++] = s + (t - s) * (ds / (ds - dt));
        }
        n = m;
        cur = 1 - cur;
    }
    if (n < 3) return 0.0;
    const auto& poly = buf[cur];
    double area = 0;
    glm::dvec2 c(0.0);
    for (size_t i = 1; i + 1 < n; ++i) {
        const double w = cross2(poly[0], poly[i], poly[i + 1]);
        area += w;
        c += (poly[0] + poly[i] + poly[i + 1]) * (w / 3.0);
    }
    if (!(area > 0)) return 0.0;
    centroid = c / area;
    return 0.5 * area;
}

}  // namespace

void exteriorRelations(const CellGraph& g, const Camera& camera, std::span<const uint32_t> faces,
                       std::vector<std::pair<uint32_t, uint32_t>>& out) {
    const Screen scr(camera);
    std::vector<Projected> pr;
    pr.reserve(faces.size());
    for (uint32_t fi : faces) {
        const glm::dvec4& pl = g.boundaryPlane[fi];
        const glm::dvec3 n(pl);
        const double side = scr.persp ? glm::dot(n, camera.eye) - pl.w : -glm::dot(n, scr.f);
        if (side == 0.0) continue;  // seen edge-on: no ray crosses it
        Projected p{};
        bool ok = true;
        for (size_t k = 0; k < 3 && ok; ++k)
            ok = scr.project(g.boundaryCorners[fi][k], 1e-9 * camera.zNear, p.v[k]);
        if (!ok) continue;
        double a = cross2(p.v[0], p.v[1], p.v[2]);
        if (a < 0) {
            std::swap(p.v[1], p.v[2]);
            a = -a;
        }
        if (!(a > 0)) continue;
        p.area = 0.5 * a;
        p.lo = glm::min(glm::min(p.v[0], p.v[1]), p.v[2]);
        p.hi = glm::max(glm::max(p.v[0], p.v[1]), p.v[2]);
        p.face = fi;
        p.front = side > 0.0;
        pr.push_back(p);
    }
    // Sweep over x: pairs whose x-ranges overlap.
    std::sort(pr.begin(), pr.end(), [](const Projected& a, const Projected& b) {
        return a.lo.x < b.lo.x || (a.lo.x == b.lo.x && a.face < b.face);
    });
    for (size_t i = 0; i < pr.size(); ++i)
        for (size_t j = i + 1; j < pr.size() && pr[j].lo.x < pr[i].hi.x; ++j) {
            if (pr[i].front == pr[j].front) continue;
            const Projected& fa = pr[i].front ? pr[i] : pr[j];
            const Projected& fb = pr[i].front ? pr[j] : pr[i];
            const uint32_t ta = g.boundaryTet[fa.face], tb = g.boundaryTet[fb.face];
            if (ta == tb || fa.lo.y >= fb.hi.y || fb.lo.y >= fa.hi.y) continue;
            glm::dvec2 c(0.0);
            if (overlap(fa, fb, c) <= 1e-9 * std::min(fa.area, fb.area)) continue;
            const double da = scr.depth(c, g.boundaryPlane[fa.face]);
            const double db = scr.depth(c, g.boundaryPlane[fb.face]);
            if (da > db) out.push_back({ta, tb});
        }
}

}  // namespace tetrast::sort
