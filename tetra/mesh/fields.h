// Analytic scalar fields for generated meshes (docs/scene-format.md): constant, linear, sphere,
// gaussians, orbital. Evaluated in binary64 on the host (data generation, not emulation).
#pragma once

#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "core/tet_mesh.h"

namespace tetrast::tetra {

struct Gaussian {
    glm::dvec3 center{0.0};
    double sigma = 0.25;
    double amplitude = 1.0;
};

struct AnalyticField {
    enum class Kind { Constant, Linear, Sphere, Gaussians, Orbital } kind = Kind::Linear;
    double value = 1.0;            // constant
    glm::dvec3 gradient{1, 0, 0};  // linear: s = gradient·p + offset
    double offset = 0.0;
    glm::dvec3 center{0.0};           // sphere: s = |p − center|; orbital centre
    std::vector<Gaussian> gaussians;  // gaussians: Σ a·exp(−|p−c|²/(2σ²))
    double orbitalScale = 8.0;        // orbital: Bohr radii per world unit

    double operator()(const glm::dvec3& p) const;
    static Kind parseKind(const std::string& name);  // throws InputError listing the names
};

// Evaluates the field at every vertex and stores it as field `name` (made active).
void applyField(TetMesh& mesh, const AnalyticField& f, const std::string& name = "scalar");

}  // namespace tetrast::tetra
