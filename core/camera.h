// core::Camera — orthographic and perspective cameras with GL-convention matrices.
// Pixel (i, j) (j = 0 is the top row of the image) samples the ray through its centre
// (i + ½, j + ½) (docs/algorithms.md §1). Window y in GL runs bottom-up: window y = height − j.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace tetrast {

enum class Projection { Orthographic, Perspective };

struct Ray {
    glm::dvec3 origin;
    glm::dvec3 dir;  // unit length
    double tNear;    // ray parameter of the near plane (0 for perspective from the eye)
};

struct Camera {
    Projection projection = Projection::Perspective;
    glm::dvec3 eye{0, 0, 5};
    glm::dvec3 target{0, 0, 0};
    glm::dvec3 up{0, 1, 0};
    double fovYDeg = 30.0;     // perspective: full vertical field of view
    double orthoHeight = 2.0;  // orthographic: view height in world units
    double zNear = 0.01;
    double zFar = 100.0;
    int width = 512;
    int height = 512;

    double aspect() const { return static_cast<double>(width) / static_cast<double>(height); }
    glm::dmat4 view() const;              // world → eye (glm::lookAt)
    glm::dmat4 projectionMatrix() const;  // eye → clip (glm::perspective / glm::ortho)
    glm::dmat4 viewProjection() const { return projectionMatrix() * view(); }
    glm::dvec3 viewDir() const;  // unit vector eye → target

    // Ray through window position (px, py) with py measured from the image top, e.g. the
    // centre of pixel (i, j) is (i + 0.5, j + 0.5). Orthographic rays start on the near
    // plane; perspective rays start at the eye with tNear at the near plane.
    Ray ray(double px, double py) const;

    // Validates the camera (finite, eye != target, up not parallel, positive sizes); throws
    // InputError with `context` naming the scene key.
    void validate(const char* context = "camera") const;
};

}  // namespace tetrast
