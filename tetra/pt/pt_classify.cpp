#include "tetra/pt/pt_classify.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "core/error.h"

namespace tetrast::tetra {

namespace {

struct Proj {
    double x, y;  // normalised device coordinates
};

double orient(const Proj& a, const Proj& b, const Proj& c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Where the eye ray through point q meets the plane of triangle (a, b, c); returns the ray
// parameter along `dir` from q (positive: the plane lies behind q).
double rayPlane(const glm::dvec3& q, const glm::dvec3& dir, const glm::dvec3& a,
                const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const double den = glm::dot(n, dir);
    if (den == 0.0) return 0.0;  // ray in the face plane: zero thickness
    return glm::dot(n, a - q) / den;
}

PtVertex corner(const glm::dvec3& p, double s) { return {p, p, s, s, 0.0}; }

// The eye ray's direction through x.
struct Rays {
    bool perspective;
    glm::dvec3 eye, viewDir;
    glm::dvec3 through(const glm::dvec3& x) const {
        return perspective ? glm::normalize(x - eye) : viewDir;
    }
};

// The three vertices other than i, in index order.
std::array<int, 3> others(int i) {
    std::array<int, 3> o{};
    size_t n = 0;
    for (int k = 0; k < 4; ++k)
        if (k != i) o[n++] = k;
    return o;
}

// Class 1 for vertex i (it projects inside the triangle of the other three): the thick
// vertex where its eye ray meets the opposite face, fanned to the three others.
PtFan class1Fan(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s, int i,
                const Rays& rays) {
    const std::array<int, 3> o = others(i);
    const glm::dvec3& v = p[static_cast<size_t>(i)];
    const glm::dvec3 dir = rays.through(v);
    const glm::dvec3 &a = p[static_cast<size_t>(o[0])], &b = p[static_cast<size_t>(o[1])],
                     &c = p[static_cast<size_t>(o[2])];
    const double t = rayPlane(v, dir, a, b, c);
    const glm::dvec3 hit = v + dir * t;
    // Scalar at the hit point: barycentric on the opposite face (linear field).
    const glm::dvec3 nrm = glm::cross(b - a, c - a);
    const double area2 = glm::dot(nrm, nrm);
    double sHit = s[static_cast<size_t>(i)];
    if (area2 > 0.0) {
        const double wa = glm::dot(glm::cross(c - b, hit - b), nrm) / area2;
        const double wb = glm::dot(glm::cross(a - c, hit - c), nrm) / area2;
        const double wc = 1.0 - wa - wb;
        sHit = wa * s[static_cast<size_t>(o[0])] + wb * s[static_cast<size_t>(o[1])] +
               wc * s[static_cast<size_t>(o[2])];
    }
    // t >= 0: the vertex is in front and the face behind it.
    const PtVertex thick = t >= 0.0 ? PtVertex{v, hit, s[static_cast<size_t>(i)], sHit, t}
                                    : PtVertex{hit, v, sHit, s[static_cast<size_t>(i)], -t};
    PtFan fan;
    fan.ptClass = 1;
    fan.triangleCount = 3;
    fan.vertex = {thick, corner(a, s[static_cast<size_t>(o[0])]),
                  corner(b, s[static_cast<size_t>(o[1])]), corner(c, s[static_cast<size_t>(o[2])]),
                  corner(v, s[static_cast<size_t>(i)])};
    fan.triangle = {{{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {0, 0, 0}}};
    return fan;
}

// How far vertex i is from lying inside the others' triangle (0: inside or on a border).
double insideViolation(const std::array<Proj, 4>& q, int i) {
    const std::array<int, 3> o = others(i);
    const Proj& x = q[static_cast<size_t>(i)];
    const double d0 = orient(q[static_cast<size_t>(o[0])], q[static_cast<size_t>(o[1])], x);
    const double d1 = orient(q[static_cast<size_t>(o[1])], q[static_cast<size_t>(o[2])], x);
    const double d2 = orient(q[static_cast<size_t>(o[2])], q[static_cast<size_t>(o[0])], x);
    const double pos = std::max({d0, d1, d2}), neg = -std::min({d0, d1, d2});
    return std::min(std::max(neg, 0.0), std::max(pos, 0.0));
}

// Class 2 for the opposite edges (e[0], e[1]) and (e[2], e[3]) when their projections cross:
// the thick vertex spans the two edges' points on the eye ray through the crossing.
bool class2Fan(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
               const std::array<Proj, 4>& q, const std::array<glm::dvec4, 4>& clip,
               const int (&e)[4], const Rays& rays, PtFan& fan) {
    const Proj &A = q[static_cast<size_t>(e[0])], &B = q[static_cast<size_t>(e[1])],
               &C = q[static_cast<size_t>(e[2])], &D = q[static_cast<size_t>(e[3])];
    const double dc = orient(A, B, C), dd = orient(A, B, D);
    const double da = orient(C, D, A), db = orient(C, D, B);
    if (!((dc > 0) != (dd > 0) && (da > 0) != (db > 0))) return false;
    // Screen-space crossing parameters; mapped back to object space below through the
    // 3D closest points of the two edge lines (they meet the same eye ray).
    const glm::dvec3 &a = p[static_cast<size_t>(e[0])], &b = p[static_cast<size_t>(e[1])],
                     &c = p[static_cast<size_t>(e[2])], &d = p[static_cast<size_t>(e[3])];
    const double alpha = da / (da - db);  // along A→B in screen space
    // Perspective: screen-linear alpha maps to object-space u through clip w.
    double u = alpha;
    if (rays.perspective) {
        const double wa = clip[static_cast<size_t>(e[0])].w, wb = clip[static_cast<size_t>(e[1])].w;
        u = (alpha / wb) / ((1.0 - alpha) / wa + alpha / wb);
    }
    const glm::dvec3 x1 = a + (b - a) * u;
    const glm::dvec3 dir = rays.through(x1);
    // The eye ray through x1 meets line c–d: solve x1 + t·dir = c + v·(d − c) in least squares.
    const glm::dvec3 cd = d - c;
    const glm::dvec3 w0 = x1 - c;
    const double aa = glm::dot(dir, dir), bb = glm::dot(dir, cd), cc = glm::dot(cd, cd);
    const double dd0 = glm::dot(dir, w0), ee = glm::dot(cd, w0);
    const double den = aa * cc - bb * bb;
    double t = 0.0, v = 0.5;
    if (den > 0.0) {
        t = (bb * ee - cc * dd0) / den;
        v = (aa * ee - bb * dd0) / den;
    }
    v = std::clamp(v, 0.0, 1.0);
    const glm::dvec3 x2 = c + cd * v;
    const double s1 = s[static_cast<size_t>(e[0])] +
                      (s[static_cast<size_t>(e[1])] - s[static_cast<size_t>(e[0])]) * u;
    const double s2 = s[static_cast<size_t>(e[2])] +
                      (s[static_cast<size_t>(e[3])] - s[static_cast<size_t>(e[2])]) * v;
    const double len = glm::length(x2 - x1);
    PtVertex thick = t >= 0.0 ? PtVertex{x1, x2, s1, s2, len} : PtVertex{x2, x1, s2, s1, len};
    fan.ptClass = 2;
    fan.triangleCount = 4;
    fan.vertex = {thick, corner(a, s[static_cast<size_t>(e[0])]),
                  corner(c, s[static_cast<size_t>(e[2])]), corner(b, s[static_cast<size_t>(e[1])]),
                  corner(d, s[static_cast<size_t>(e[3])])};
    // Around the crossing: a, c, b, d alternate edge ends, so the fan closes.
    fan.triangle = {{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}}};
    return true;
}

}  // namespace

PtFan classifyTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
                  const glm::dmat4& viewProj, bool perspective, const glm::dvec3& eye,
                  const glm::dvec3& viewDir) {
    std::array<glm::dvec4, 4> clip;
    for (size_t i = 0; i < 4; ++i) clip[i] = viewProj * glm::dvec4(p[i], 1.0);
    return classifyTet(p, s, clip, perspective, eye, viewDir);
}

PtFan classifyTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
                  const std::array<glm::dvec4, 4>& clip, bool perspective, const glm::dvec3& eye,
                  const glm::dvec3& viewDir) {
    std::array<Proj, 4> q;
    for (size_t i = 0; i < 4; ++i) {
        const glm::dvec4& c = clip[i];
        TETRAST_CHECK(c.w > 0.0);
        q[i] = {c.x / c.w, c.y / c.w};
    }
    const Rays rays{perspective, eye, viewDir};
    int best = 0;
    double bestViolation = insideViolation(q, 0);
    for (int i = 1; i < 4; ++i)
        if (const double vi = insideViolation(q, i); vi < bestViolation) {
            best = i;
            bestViolation = vi;
        }
    if (bestViolation == 0.0) return class1Fan(p, s, best, rays);

    // Class 2: the projections of one pair of opposite edges cross.
    const int pairs[3][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}};
    PtFan fan;
    for (const auto& e : pairs)
        if (class2Fan(p, s, q, clip, e, rays, fan)) return fan;
    // Four points always have one inside the others' triangle or a crossing pair of
    // segments; only rounding in the orientation tests can leave us here. Take the vertex
    // that is closest to inside.
    return class1Fan(p, s, best, rays);
}

}  // namespace tetrast::tetra
