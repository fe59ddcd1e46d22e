// Point arrays from interleaved triples and from grid axes (tetra/mesh/points.h).
#include "tetra/mesh/points.h"

namespace tetrast::tetra {

void setPointsXyz(TetMesh& mesh, std::span<const double> xyz) {
    const size_t n = xyz.size() / 3;
    mesh.x.resize(n);
    mesh.y.resize(n);
    mesh.z.resize(n);
    for (size_t i = 0; i < n; ++i) {
        mesh.x[i] = xyz[3 * i];
        mesh.y[i] = xyz[3 * i + 1];
        mesh.z[i] = xyz[3 * i + 2];
    }
}

void setRectilinearPoints(TetMesh& mesh, std::span<const double> xs, std::span<const double> ys,
                          std::span<const double> zs) {
    const size_t n = xs.size() * ys.size() * zs.size();
    mesh.x.resize(n);
    mesh.y.resize(n);
    mesh.z.resize(n);
    size_t p = 0;
    for (const double z : zs)
        for (const double y : ys)
            for (const double x : xs) {
                mesh.x[p] = x;
                mesh.y[p] = y;
                mesh.z[p] = z;
                ++p;
            }
}

std::vector<double> uniformAxis(double origin, double spacing, uint32_t n) {
    std::vector<double> axis(n);
    for (uint32_t i = 0; i < n; ++i) axis[i] = origin + spacing * static_cast<double>(i);
    return axis;
}

}  // namespace tetrast::tetra
