#include "core/limits.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>

namespace tetrast {

namespace {

uint64_t defaultBudget() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    const uint64_t ram = pages > 0 && page > 0
                             ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(page)
                             : uint64_t{8} << 30;
    return std::max<uint64_t>(ram / 4 * 3, uint64_t{256} << 20);
}

std::atomic<uint64_t>& budget() {
    static std::atomic<uint64_t> b{defaultBudget()};
    return b;
}

}  // namespace

size_t checkedMul(size_t a, size_t b, const FileLoc& loc, std::string_view what) {
    size_t r;
    if (__builtin_mul_overflow(a, b, &r))
        throw InputError(loc, fmt::format("{}: {} x {} does not fit in 64 bits", what, a, b));
    return r;
}

size_t checkedProduct(std::initializer_list<size_t> factors, const FileLoc& loc,
                      std::string_view what) {
    size_t r = 1;
    bool overflow = false;
    for (size_t f : factors) overflow |= __builtin_mul_overflow(r, f, &r);
    if (overflow) {
        std::string list;
        for (size_t f : factors) list += (list.empty() ? "" : " x ") + std::to_string(f);
        throw InputError(loc, fmt::format("{}: {} does not fit in 64 bits", what, list));
    }
    return r;
}

size_t checkedAdd(size_t a, size_t b, const FileLoc& loc, std::string_view what) {
    size_t r;
    if (__builtin_add_overflow(a, b, &r))
        throw InputError(loc, fmt::format("{}: {} + {} does not fit in 64 bits", what, a, b));
    return r;
}

uint64_t memoryBudget() { return budget().load(std::memory_order_relaxed); }

void setMemoryBudget(uint64_t bytes) { budget().store(bytes, std::memory_order_relaxed); }

uint64_t parseByteSize(std::string_view text, const std::string& where) {
    double v = 0;
    const char* end = text.data() + text.size();
    const auto [p, ec] = std::from_chars(text.data(), end, v);
    std::string unit(p, end);
    for (char& c : unit) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    double scale = -1;
    if (unit.empty() || unit == "b") scale = 1;
    if (unit == "k" || unit == "kib" || unit == "kb") scale = 0x1p10;
    if (unit == "m" || unit == "mib" || unit == "mb") scale = 0x1p20;
    if (unit == "g" || unit == "gib" || unit == "gb") scale = 0x1p30;
    if (unit == "t" || unit == "tib" || unit == "tb") scale = 0x1p40;
    const double bytes = v * scale;
    if (ec != std::errc{} || scale < 0 || !(bytes >= 1) || !(bytes < 0x1p63))
        throw InputError(FileLoc(where),
                         fmt::format("'{}' is not a memory size, expected a positive number of "
                                     "bytes with an optional unit K, M, G or T (e.g. 512M, 4G)",
                                     text));
    return static_cast<uint64_t>(bytes);
}

std::string formatBytes(uint64_t bytes) {
    const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    double v = static_cast<double>(bytes);
    while (v >= 1024.0 && u < 6) {
        v /= 1024.0;
        ++u;
    }
    if (u == 0) return fmt::format("{} bytes", bytes);
    return v >= 10 ? fmt::format("{:.0f} {}", std::floor(v), units[u])
                   : fmt::format("{:.1f} {}", std::floor(v * 10) / 10, units[u]);
}

size_t requireMemory(size_t count, size_t bytesEach, const FileLoc& loc, std::string_view what) {
    size_t bytes;
    const bool overflow = __builtin_mul_overflow(count, bytesEach, &bytes);
    if (overflow || bytes > memoryBudget())
        throw InputError(
            loc, fmt::format("this file asks for {} of {} ({} x {} bytes), more than "
                             "the memory budget of {} (--max-memory)",
                             overflow ? std::string("more than 16 EiB") : formatBytes(bytes), what,
                             count, bytesEach, formatBytes(memoryBudget())));
    return count;
}

void requireInputFile(const std::filesystem::path& file, std::string_view what,
                      const FileLoc& loc) {
    const FileLoc at = loc.file.empty() ? FileLoc(file.string()) : loc;
    const std::string prefix =
        loc.file.empty() ? std::string() : fmt::format("'{}' ", file.string());
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec))
        throw InputError(at, fmt::format("{}is a directory, expected {}", prefix, what));
}

}  // namespace tetrast
