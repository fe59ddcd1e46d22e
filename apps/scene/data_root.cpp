// The data root (data_root.h). TETRAST_REPO_DATA is defined for this file only (top-level
// CMakeLists.txt), so no other object's compile line depends on where the checkout is.
#include "apps/scene/data_root.h"

#include <cstdlib>

#ifndef TETRAST_REPO_DATA
#error "TETRAST_REPO_DATA (the repository's data/ folder) must be defined by the build"
#endif

namespace tetrast::scene {

DataRoot dataRoot() {
    if (const char* env = std::getenv("TETRAST_DATA"); env && *env) return {env, "$TETRAST_DATA"};
    return {TETRAST_REPO_DATA, "the repository's data/"};
}

}  // namespace tetrast::scene
