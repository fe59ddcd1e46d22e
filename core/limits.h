// Limits on what an input file may ask for: checked size arithmetic and the memory budget.
// Every size a reader computes from numbers in a file goes through checkedMul / checkedAdd
// (an InputError at the file's location instead of a wrapped product), and every allocation
// sized by such a number is first checked against the process-wide memory budget
// (`--max-memory`; default 3/4 of physical RAM), so a 15-byte header cannot ask for
// gigabytes and end in std::bad_alloc or the OOM killer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>

#include "core/error.h"

namespace tetrast {

// a * b; InputError at `loc` ("<what>: a x b overflows 64 bits") when it does not fit.
size_t checkedMul(size_t a, size_t b, const FileLoc& loc, std::string_view what);
// The product of all factors, checked as above (the message lists every factor).
size_t checkedProduct(std::initializer_list<size_t> factors, const FileLoc& loc,
                      std::string_view what);
size_t checkedAdd(size_t a, size_t b, const FileLoc& loc, std::string_view what);

// The memory budget in bytes (default: 3/4 of physical RAM, at least 256 MiB).
uint64_t memoryBudget();
void setMemoryBudget(uint64_t bytes);
// Parses "512M", "4G", "1.5GiB", "1000000" (bytes) etc.; InputError naming `where` if not a
// positive size.
uint64_t parseByteSize(std::string_view text, const std::string& where);
// "48 GiB", "512 MiB", "12 KiB", "100 bytes".
std::string formatBytes(uint64_t bytes);

// Throws InputError at `loc` unless count items of bytesEach bytes fit in the budget:
// "this file asks for 48 GiB of points (2000000000 x 24 bytes), more than the memory
// budget of 12 GiB (--max-memory)". Returns count (for use in a resize expression).
size_t requireMemory(size_t count, size_t bytesEach, const FileLoc& loc, std::string_view what);

// Throws InputError at `loc` (default: the path) if `file` is a directory: "is a directory,
// expected <what>" (e.g. "a mesh file"). A missing file is left to the caller's open.
void requireInputFile(const std::filesystem::path& file, std::string_view what,
                      const FileLoc& loc = {});

}  // namespace tetrast
