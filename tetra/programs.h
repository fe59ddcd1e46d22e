// The GPU program texts the algorithms send to the emulated device (design.md §1): files in
// tetra/programs/ (`*.vp` vertex programs, `*.fp` fragment programs, `*.ts` texture-shader
// and `*.rc` register-combiner scripts), embedded at build time (cmake/TetrastResources.cmake)
// and assembled at run time by our own assemblers, as a 2002 driver received them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace tetrast::tetra {

// The text of program file `name` (e.g. "vicp_gf3.vp"). Unknown name: InputError listing the
// names that exist.
std::string_view programText(std::string_view name);
// Every embedded program's file name, sorted.
std::vector<std::string> programNames();

namespace detail {
struct ProgramResource {
    const char* name;
    const char* text;
};
extern const ProgramResource kProgramResources[];  // terminated by {nullptr, nullptr}
}  // namespace detail

}  // namespace tetrast::tetra
