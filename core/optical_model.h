// core::OpticalModel — the one optical model every renderer integrates (docs/algorithms.md §1).
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/enum_names.h"

namespace tetrast {

enum class OpticalModel { EmissionAbsorption, Emission, Absorption, Mip, Isosurface };

inline constexpr auto kOpticalModelNames =
    enumNames<OpticalModel>({"emission_absorption", "emission", "absorption", "mip", "isosurface"});
inline std::string_view toString(OpticalModel m) { return kOpticalModelNames.name(m); }
// Throws InputError listing the valid names.
OpticalModel parseOpticalModel(std::string_view name);
// Order independent models need no visibility sort (docs/algorithms.md §2).
bool isOrderIndependent(OpticalModel m);

struct DirectionalLight {
    glm::dvec3 direction{0, 0, 1};  // towards the light, world space (normalised on load)
    double diffuse = 1.0;
};

struct Isovalue {
    double value;
    std::array<double, 3> color;
};

// Linear ramp of the contribution with eye-space distance along the view direction:
// factor = 1 at depth <= nearDepth, `farFactor` at depth >= farDepth.
struct DepthCue {
    double nearDepth = 0.0;
    double farDepth = 1.0;
    double farFactor = 0.0;
    double factor(double depth) const;
};

// Lighting of emission_absorption (convexification paper): emission scaled by
// ambient + diffuse·max(0, G·L) (+ specular), G the interpolated scalar gradient.
struct VolumeLighting {
    double ambient = 0.3;
    double diffuse = 0.7;
    double specular = 0.0;
    double shininess = 16.0;
    glm::dvec3 lightDir{0, 0, 1};
};

struct OpticalParams {
    OpticalModel model = OpticalModel::EmissionAbsorption;
    double mipUnitLength = 1.0;       // u: mip alpha = 1 − exp(−tau·u) (docs/algorithms.md)
    std::vector<Isovalue> isovalues;  // isosurface model
    double isoAmbient = 0.2;
    std::vector<DirectionalLight> lights;  // isosurface flat shading
    std::optional<DepthCue> depthCue;
    std::optional<VolumeLighting> lighting;  // emission_absorption only
};

}  // namespace tetrast
