#include "core/optical_model.h"

#include "core/error.h"

namespace tetrast {

OpticalModel parseOpticalModel(std::string_view name) {
    if (const auto m = kOpticalModelNames.parse(name)) return *m;
    throw InputError("unknown optical model '" + std::string(name) +
                     "' (expected one of: " + kOpticalModelNames.list() + ")");
}

bool isOrderIndependent(OpticalModel m) {
    return m == OpticalModel::Emission || m == OpticalModel::Absorption || m == OpticalModel::Mip;
}

double DepthCue::factor(double depth) const {
    if (depth <= nearDepth) return 1.0;
    if (depth >= farDepth) return farFactor;
    const double w = (depth - nearDepth) / (farDepth - nearDepth);
    return 1.0 + (farFactor - 1.0) * w;
}

}  // namespace tetrast
