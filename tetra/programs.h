// The GPU program texts the algorithms send to the emulated device (docs/algorithms.md): files in
// tetra/programs/ (`*.vp` vertex programs, `*.fp` fragment programs, `*.ts` texture-shader
// and `*.rc` register-combiner scripts), embedded at build time (cmake/TetrastResources.cmake)
// and assembled at run time by our own assemblers, as a 2002 driver received them.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace tetrast::tetra {

// The text of program file `name` (e.g. "vicp_gf3.vp"). Unknown name: InputError listing the
// names that exist.
std::string_view programText(std::string_view name);
// Every embedded program's file name, sorted.
std::vector<std::string> programNames();

// Variant selection inside a program text, the way an application of the era assembled its
// programs from pieces: a line `#if key=value[|value...]` keeps the lines up to the next
// `#endif` only when choices[key] is one of the values (blocks do not nest). Both
// lines are comments to the ARB/NV assemblers and are kept as empty lines, so the line
// numbers of assembler errors stay those of the file. InputError (`name:line: ...`) for a key
// missing from `choices`, a nested or unterminated `#if`, or an `#endif` without one.
using ProgramChoices = std::map<std::string, std::string, std::less<>>;
std::string selectProgramText(std::string_view text, std::string_view name,
                              const ProgramChoices& choices);

namespace detail {
struct ProgramResource {
    const char* name;
    const char* text;
};
extern const ProgramResource kProgramResources[];  // terminated by {nullptr, nullptr}
}  // namespace detail

}  // namespace tetrast::tetra
