#include "tetra/programs.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"

namespace tetrast::tetra {

std::string_view programText(std::string_view name) {
    for (const detail::ProgramResource* r = detail::kProgramResources; r->name; ++r)
        if (name == r->name) return r->text;
    std::string known;
    for (const std::string& n : programNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(fmt::format("no GPU program named '{}' is built in (there are: {})", name,
                                 known.empty() ? "none" : known));
}

std::vector<std::string> programNames() {
    std::vector<std::string> names;
    for (const detail::ProgramResource* r = detail::kProgramResources; r->name; ++r)
        names.emplace_back(r->name);
    std::sort(names.begin(), names.end());
    return names;
}

}  // namespace tetrast::tetra
