// reference::VolumeIntegrator — the ground truth of a (morphed) 3D-texture volume: the
// trilinear interpolant of a regular grid D, carried by a tet mesh whose vertices have
// display positions (the traced mesh) and sample-index coordinates. Inside each carrier tet
// the index coordinate is an affine function of the display position, so along a ray it is
// affine in t and the scalar is the trilinear interpolant of D along a straight line in
// index space: a cubic in t between the crossings of the voxel planes.
//
// Per ray, each traced segment is cut at the voxel-plane crossings, each piece at the roots
// of s(t) = s_k for every TF control point s_k (isolated between the critical points of the
// cubic, then bisected), so that on every sub-piece the TF is one straight line: the
// extinction τ(s(t)) is a cubic polynomial and the optical depth P(t) its exact quartic
// integral. The emission ∫ c·τ·e^{−P} dt is integrated by adaptive Gauss–Kronrod (G7/K15,
// reference/quadrature.h) with per-piece acceptance |K15 − G7| ≤ max(tol·|I|, tol·1e-3);
// alpha = 1 − exp(−ΣP) is exact. The error bound of a ray is the sum of the accepted
// |K15 − G7| (weighted by the transmittance in front) plus T·max(1, max emission) when early
// termination (T < epsilon) stops it. Emission-absorption only (docs/algorithms.md §1).
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

#include "core/optical_model.h"
#include "core/tet_mesh.h"
#include "core/transfer_function.h"
#include "reference/integrator.h"
#include "reference/tracer.h"

namespace tetrast::reference {

struct TrilinearVolume {
    std::array<uint32_t, 3> dims{};  // samples per axis (≥ 2 each)
    std::vector<double> values;      // x fastest, then y, then z
    double at(uint32_t i, uint32_t j, uint32_t k) const {
        return values[(size_t{k} * dims[1] + j) * dims[0] + i];
    }
    // The trilinear interpolant at a point of sample-index space inside the grid.
    double sample(const glm::dvec3& p) const;
};

class VolumeIntegrator {
  public:
    // `carrier`: the traced mesh (display positions, tets positively oriented); `index[v]`:
    // vertex v in sample-index space. InputError for a model other than emission_absorption
    // (lighting and depth cueing included), a size mismatch or a degenerate carrier tet.
    VolumeIntegrator(const TransferFunction& tf, const OpticalParams& optics,
                     TrilinearVolume volume, const TetMesh& carrier,
                     const std::vector<glm::dvec3>& index, const IntegratorOptions& opt = {});

    // The segments of the ray origin + t·dir through the carrier, in increasing t.
    RayResult integrate(std::span<const Segment> segments, const glm::dvec3& origin,
                        const glm::dvec3& dir) const;

    const TrilinearVolume& volume() const { return volume_; }

  private:
    struct Piece;
    void integratePiece(const Piece& p, RayResult& r, double& T) const;

    TransferFunction tf_;
    TrilinearVolume volume_;
    IntegratorOptions opt_;
    std::vector<std::array<double, 12>> map_;  // per tet: index = M·X + b (M row-major, b)
    double maxEmission_ = 1;
};

}  // namespace tetrast::reference
