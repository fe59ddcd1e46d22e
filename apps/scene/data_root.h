// The data root: the folder that scene paths written "data:REL" name (docs/scene-format.md,
// "Paths"). It is $TETRAST_DATA when that is set and not empty, else the repository's data/
// folder (the path is compiled in from the source tree this binary was built from).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace tetrast::scene {

// The prefix that marks a path relative to the data root.
inline constexpr std::string_view kDataPrefix = "data:";

struct DataRoot {
    std::filesystem::path dir;
    // How it was chosen, for messages: "$TETRAST_DATA" or "the repository's data/".
    std::string origin;
};

DataRoot dataRoot();

}  // namespace tetrast::scene
