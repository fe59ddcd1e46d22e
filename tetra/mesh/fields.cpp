// The analytic scalar fields of tetra/mesh/fields.h, evaluated in binary64.
#include "tetra/mesh/fields.h"

#include <cmath>
#include <glm/geometric.hpp>

#include "core/error.h"

namespace tetrast::tetra {

double AnalyticField::operator()(const glm::dvec3& p) const {
    switch (kind) {
        case Kind::Constant:
            return value;
        case Kind::Linear:
            return glm::dot(gradient, p) + offset;
        case Kind::Sphere:
            return glm::length(p - center);
        case Kind::Gaussians: {
            double s = 0.0;
            for (const Gaussian& g : gaussians) {
                const glm::dvec3 d = p - g.center;
                s += g.amplitude * std::exp(-glm::dot(d, d) / (2.0 * g.sigma * g.sigma));
            }
            return s;
        }
        case Kind::Orbital: {
            // Hydrogen 3d_z² density |ψ_320|² ∝ r⁴ e^{−2r/3} (3cos²θ − 1)², normalised so its
            // maximum over space is 1 (attained on the z axis at r = 6).
            const glm::dvec3 q = (p - center) * orbitalScale;
            const double r2 = glm::dot(q, q);
            const double r = std::sqrt(r2);
            const double ang = 3.0 * q.z * q.z - r2;  // r²(3cos²θ − 1)
            const double dens = ang * ang * std::exp(-2.0 * r / 3.0);
            const double peak = 4.0 * 1296.0 * std::exp(-4.0);  // (2·36)² e^{−4} at r = 6, θ = 0
            return dens / peak;
        }
    }
    TETRAST_UNREACHABLE();
}

AnalyticField::Kind AnalyticField::parseKind(const std::string& n) {
    if (n == "constant") return Kind::Constant;
    if (n == "linear") return Kind::Linear;
    if (n == "sphere") return Kind::Sphere;
    if (n == "gaussians") return Kind::Gaussians;
    if (n == "orbital") return Kind::Orbital;
    throw InputError("unknown field type '" + n +
                     "' (expected constant, linear, sphere, gaussians or orbital)");
}

void applyField(TetMesh& mesh, const AnalyticField& f, const std::string& name) {
    std::vector<double> v(mesh.vertexCount());
    for (size_t i = 0; i < v.size(); ++i) v[i] = f(mesh.position(static_cast<uint32_t>(i)));
    mesh.setField(name, std::move(v));
}

}  // namespace tetrast::tetra
