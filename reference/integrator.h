// reference::Integrator — exact integration of the optical model of docs/algorithms.md §1 along the
// segments of one ray, plus an independent adaptive-quadrature mode.
//
// Every segment is split where the integrand stops being polynomial: at the TF control-point
// scalars, at the depth-cue ramp ends, and where a lighting dot product changes sign. On each
// piece (ray parameter u in [0, 1]) colour c(u), extinction τ(u) and the depth-cue factor are
// linear and the lighting factor is a polynomial, so the emission weight w(u) = c·cue·light is
// a polynomial and the optical depth P(u) = ∫₀ᵘ τ·h is quadratic.
//
// Exact mode (Williams & Max 1992 closed forms): alpha = 1 − exp(−P(1)) exactly, and
//   C = ∫₀¹ w(u)·τ(u)h·e^{−P(u)} du = Σ_k w_k (r₀ m_k + r₁ m_{k+1}),  r(u) = τ(u)h = r₀ + r₁u,
// with the moments m_k = ∫₀¹ uᵏ e^{−P(u)} du. Their erf/Dawson closed forms cancel badly for
// small extinction or short pieces, so m_k are evaluated from the convergent power series of
// e^{−P(u)} (coefficients d_{i+1} = −(r₀ d_i + r₁ d_{i−1})/(i + 1)), m_k = Σ d_i/(i + k + 1),
// on sub-pieces whose optical depth is at most 1 (bounded cancellation, relative error
// ~1e-15, terms summed to 1e-18). emission / absorption / mip / isosurface are polynomial or
// elementary closed forms (no series needed).
//
// Quadrature mode: each piece by adaptive Gauss–Kronrod (G7/K15) of the integrand evaluated
// pointwise with TransferFunction::evaluate, std::pow for specular, DepthCue::factor; optical
// depth by 3-point Gauss–Legendre (exact for linear τ). A piece is accepted when
// |K15 − G7| <= max(tol·|I|, tol·1e-3·(piece share)) (tol default 1e-11); the estimates are
// added to the error bound. mip by golden-section search, isosurface by bisection.
//
// Conventions (docs/algorithms.md §1; stated here because every renderer must match them):
//  * emission_absorption: rgb = ∫ cue·light·c·τ·T dt, a = 1 − T(end); cue scales emission only.
//  * emission: rgb = ∫ cue·c·τ dt, a = ∫ cue·τ dt (additive, unclamped).
//  * absorption: rgb = 0, a = 1 − exp(−∫ cue·τ dt) (cue scales extinction), so the image is
//    background·T after compositing.
//  * mip: per channel max over the ray of cue·c (rgb) and 1 − exp(−τ·u) (a, no cue).
//  * isosurface: first crossing t* of any isovalue v ((s0 − v)(s1 − v) <= 0 with s0 != s1);
//    rgb = colour·(isoAmbient + Σ diffuse·max(0, n·l))·cue, a = 1, n the tet gradient
//    normalised and faced toward the viewer (n·dir <= 0).
//  * lighting (emission_absorption): light = ambient + diffuse·max(0, G·L)
//    + specular·max(0, G·H)^shininess, G the barycentric interpolation of normalised
//    per-vertex gradients (tracer.h), L = lightDir normalised, H = normalize(L − dir). Exact
//    mode needs an integer shininess in [0, 64] (else UnsupportedError; quadrature handles
//    any).
//  * background (composite()): out = C + (1 − clamp(a, 0, 1))·background.
//  * early termination (emission_absorption, absorption): stop when T < epsilon; the error
//    bound adds T·max(1, max emission).
#pragma once

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

#include "core/image.h"
#include "core/optical_model.h"
#include "core/transfer_function.h"
#include "reference/tracer.h"

namespace tetrast::reference {

enum class IntegrationMode { Exact, Quadrature };

struct IntegratorOptions {
    IntegrationMode mode = IntegrationMode::Exact;
    double epsilon = 1e-6;               // early termination threshold on transmittance
    double quadratureTolerance = 1e-11;  // relative, per piece (quadrature mode)
};

// What the integrator needs to know about the ray besides its segments.
struct RayInfo {
    glm::dvec3 dir{0, 0, -1};  // unit direction
    double depth0 = 0.0;       // eye-space depth at t = 0 (along the view direction)
    double depthRate = 1.0;    // d depth / dt
};

struct RayResult {
    double r = 0, g = 0, b = 0, a = 0;  // premultiplied, before the background
    double errorBound = 0;              // bound on the absolute error of any channel
    bool terminated = false;            // early ray termination happened
};

class Integrator {
  public:
    // Validates the parameters (InputError for bad isovalues / depth cue / lighting).
    Integrator(const TransferFunction& tf, const OpticalParams& optics,
               const IntegratorOptions& opt = {});

    // `segments` in increasing t; `tracer` gives tet gradients (isosurface).
    RayResult integrate(std::span<const Segment> segments, const RayInfo& ray,
                        const Tracer& tracer) const;

    bool needsVertexGradients() const { return lighting_; }
    const IntegratorOptions& options() const { return opt_; }

  private:
    struct Piece;
    void pieces(const Segment& sg, const RayInfo& ray, std::vector<double>& xs) const;
    RayResult integrateEA(std::span<const Segment> segs, const RayInfo& ray) const;
    RayResult integrateEmission(std::span<const Segment> segs, const RayInfo& ray) const;
    RayResult integrateAbsorption(std::span<const Segment> segs, const RayInfo& ray) const;
    RayResult integrateMip(std::span<const Segment> segs, const RayInfo& ray) const;
    RayResult integrateIso(std::span<const Segment> segs, const RayInfo& ray,
                           const Tracer& tracer) const;

    // True when the TF is zero (colour and tau) over the whole scalar range of a segment.
    bool invisible(double s0, double s1) const {
        const double lo = std::min(s0, s1), hi = std::max(s0, s1);
        for (const auto& [a, b] : zeroRanges_)
            if (lo >= a && hi <= b) return true;
        return false;
    }

    TransferFunction tf_;
    OpticalParams optics_;
    std::vector<std::pair<double, double>> zeroRanges_;
    IntegratorOptions opt_;
    bool lighting_ = false;
    int shininess_ = 0;
    glm::dvec3 lightDir_{0, 0, 1};
    double maxEmission_ = 0;  // bound of cue·light·c over the TF
};

// Composites the background under a ray result: out = C + (1 − clamp(a))·background.
Rgba composite(const RayResult& r, const Rgba& background);

}  // namespace tetrast::reference
