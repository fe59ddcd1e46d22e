// Writing a whole output file so that a failure is always reported and an existing file is
// never left half written. A regular file (or a new one) is written to a temporary file in
// the same folder, flushed to disk (fsync) and renamed over the target, so the old content
// stays intact until the new one is complete — also when the target is one of the command's
// own inputs. Other targets (a terminal, a pipe, /dev/full) are written in place. Every
// write, fsync and close result is checked.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace tetrast {

// Writes `bytes` as the file `path`. Throws InputError naming the file and the system's
// reason (e.g. "No space left on device") on any failure; a temporary file is removed.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// Same for content produced by a writer into a string (e.g. a mesh writer's stream).
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::string& out)>& produce);

}  // namespace tetrast
