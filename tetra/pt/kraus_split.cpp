#include "tetra/pt/kraus_split.h"

namespace tetrast::tetra {

std::array<glm::dvec3, 4> KrausSplit::smallTet(int k) const {
    const auto& tri = piece[static_cast<size_t>(k)];
    const KrausVertex& v = vertex[tri[0]];
    return {v.front, v.back, vertex[tri[1]].front, vertex[tri[2]].front};
}

KrausSplit splitFromFan(const PtFan& fan) {
    // The PT fan already is the split: its thick vertex carries the front and back points of
    // the eye ray (class 1: the vertex and the hit on the opposite face; class 2: the two
    // points on the crossing edges) and each fan triangle (thick, corner, corner) is the
    // front triangle of one small tet whose back triangle is (back, corner, corner).
    KrausSplit out;
    out.ptClass = fan.ptClass;
    out.count = fan.triangleCount;
    for (size_t k = 0; k < 5; ++k) {
        const PtVertex& pv = fan.vertex[k];
        out.vertex[k] = {pv.position, k == 0 ? pv.back : pv.position, pv.sFront,
                         k == 0 ? pv.sBack : pv.sFront};
    }
    out.piece = fan.triangle;
    return out;
}

KrausSplit splitTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
                    const glm::dmat4& viewProj, bool perspective, const glm::dvec3& eye,
                    const glm::dvec3& viewDir) {
    return splitFromFan(classifyTet(p, s, viewProj, perspective, eye, viewDir));
}

}  // namespace tetrast::tetra
