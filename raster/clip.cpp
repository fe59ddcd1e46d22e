#include "raster/clip.h"

#include <cmath>
#include <utility>

namespace tetrast::raster {

template <class Real>
Real clipDistance(const Real* p, int plane, Real gx, Real gy) {
    switch (plane) {
        case 0:
            return p[2] + p[3];  // near: z ≥ −w
        case 1:
            return p[3] - p[2];  // far: z ≤ w
        case 2:
            return p[0] + gx * p[3];  // x ≥ −gx·w
        case 3:
            return gx * p[3] - p[0];  // x ≤ gx·w
        case 4:
            return p[1] + gy * p[3];
        default:
            return gy * p[3] - p[1];
    }
}

namespace {

template <class Real>
bool finite4(const Real* p) {
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(p[3]);
}

// V = in + t·(out − in), t = dIn/(dIn − dOut): always from the inside endpoint.
template <class Real>
void intersect(const Real* in, const Real* outV, Real dIn, Real dOut, int stride, Real* dst) {
    const Real t = dIn / (dIn - dOut);
    for (int k = 0; k < stride; ++k) dst[k] = in[k] + t * (outV[k] - in[k]);
}

template <class Real>
void copyVertex(const Real* src, int stride, Real* dst) {
    for (int k = 0; k < stride; ++k) dst[k] = src[k];
}

// Outcode of one vertex: bit p set when it is outside plane p.
template <class Real>
unsigned outcode(const Real* v, Real gx, Real gy) {
    unsigned code = 0;
    for (int p = 0; p < kClipPlaneCount; ++p)
        if (!(clipDistance(v, p, gx, gy) >= Real(0))) code |= 1u << p;
    return code;
}

}  // namespace

template <class Real>
ClipResult classifyTriangle(const Real* a, const Real* b, const Real* c, const GuardBand& guard) {
    if (!finite4(a) || !finite4(b) || !finite4(c)) return ClipResult::Invalid;
    const Real gx = static_cast<Real>(guard.gx), gy = static_cast<Real>(guard.gy);
    const unsigned ca = outcode(a, gx, gy), cb = outcode(b, gx, gy), cc = outcode(c, gx, gy);
    if ((ca & cb & cc) != 0) return ClipResult::Outside;
    if ((ca | cb | cc) == 0) return ClipResult::Inside;
    return ClipResult::Clipped;
}

template <class Real>
ClipResult clipTriangle(const Real* a, const Real* b, const Real* c, int stride,
                        const GuardBand& guard, ClipPolygon<Real>& out) {
    if (!finite4(a) || !finite4(b) || !finite4(c)) return ClipResult::Invalid;
    const Real gx = static_cast<Real>(guard.gx), gy = static_cast<Real>(guard.gy);
    const Real* tri[3] = {a, b, c};

    // Outcodes: trivial accept / reject.
    const unsigned codes[3] = {outcode(a, gx, gy), outcode(b, gx, gy), outcode(c, gx, gy)};
    if ((codes[0] & codes[1] & codes[2]) != 0) return ClipResult::Outside;
    if ((codes[0] | codes[1] | codes[2]) == 0) {
        out.count = 3;
        for (int i = 0; i < 3; ++i) copyVertex(tri[i], stride, out.v[i]);
        return ClipResult::Inside;
    }

    ClipPolygon<Real> tmp;
    ClipPolygon<Real>* src = &out;
    ClipPolygon<Real>* dst = &tmp;
    src->count = 3;
    for (int i = 0; i < 3; ++i) copyVertex(tri[i], stride, src->v[i]);
    const unsigned any = codes[0] | codes[1] | codes[2];
    for (int p = 0; p < kClipPlaneCount; ++p) {
        if (!(any & (1u << p))) continue;
        dst->count = 0;
        const int n = src->count;
        for (int i = 0; i < n; ++i) {
            const Real* cur = src->v[i];
            const Real* nxt = src->v[(i + 1) % n];
            const Real dc = clipDistance(cur, p, gx, gy);
            const Real dn = clipDistance(nxt, p, gx, gy);
            const bool inC = dc >= Real(0), inN = dn >= Real(0);
            if (inC) copyVertex(cur, stride, dst->v[dst->count++]);
            if (inC && !inN) intersect(cur, nxt, dc, dn, stride, dst->v[dst->count++]);
            if (!inC && inN) intersect(nxt, cur, dn, dc, stride, dst->v[dst->count++]);
        }
        std::swap(src, dst);
        if (src->count < 3) {
            out.count = 0;
            return ClipResult::Outside;
        }
    }
    if (src != &out) {
        out.count = src->count;
        for (int i = 0; i < src->count; ++i) copyVertex(src->v[i], stride, out.v[i]);
    }
    return ClipResult::Clipped;
}

template float clipDistance<float>(const float*, int, float, float);
template double clipDistance<double>(const double*, int, double, double);
template ClipResult classifyTriangle<float>(const float*, const float*, const float*,
                                            const GuardBand&);
template ClipResult classifyTriangle<double>(const double*, const double*, const double*,
                                             const GuardBand&);
template ClipResult clipTriangle<float>(const float*, const float*, const float*, int,
                                        const GuardBand&, ClipPolygon<float>&);
template ClipResult clipTriangle<double>(const double*, const double*, const double*, int,
                                         const GuardBand&, ClipPolygon<double>&);

}  // namespace tetrast::raster
