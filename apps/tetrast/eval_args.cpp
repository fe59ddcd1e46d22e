// Argument parsing and number printing shared by the `tetrast eval ...` subcommands.
#include "apps/tetrast/eval_args.h"

#include <fmt/format.h>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/limits.h"
#include "raster/fp32.h"
#include "raster/fp32_nan.h"

namespace tetrast::cli {

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
    size_t i = 0;
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    return s.substr(i);
}

double parseComponent(const std::string& text, const std::string& option) {
    const std::string t = trim(text);
    if (t == "inf" || t == "+inf") return std::numeric_limits<double>::infinity();
    if (t == "-inf") return -std::numeric_limits<double>::infinity();
    if (t == "nan" || t == "+nan") return std::numeric_limits<double>::quiet_NaN();
    if (t == "-nan") return -std::numeric_limits<double>::quiet_NaN();
    const bool hexFloat =
        t.find_first_of("pP") != std::string::npos && t.find_first_of("xX") != std::string::npos;
    if (hexFloat) {  // C99 hex float, e.g. -0x1p-60
        const bool neg = !t.empty() && t[0] == '-';
        const size_t x = t.find_first_of("xX");
        double v = 0;
        const char* b = t.data() + x + 1;
        auto [p, ec] = std::from_chars(b, t.data() + t.size(), v, std::chars_format::hex);
        if (ec != std::errc() || p != t.data() + t.size() || x != (neg || t[0] == '+' ? 2u : 1u))
            throw UsageError(fmt::format("{}: '{}' is not a hex float like 0x1.8p-3", option, t));
        return neg ? -v : v;
    }
    if (t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) {
        uint32_t bits = 0;
        auto [p, ec] = std::from_chars(t.data() + 2, t.data() + t.size(), bits, 16);
        if (ec != std::errc() || p != t.data() + t.size() || t.size() > 10)
            throw UsageError(
                fmt::format("{}: '{}' is not a binary32 bit pattern (0x followed "
                            "by up to 8 hex digits)",
                            option, t));
        return raster::widenF32(raster::f32FromBits(bits));  // a NaN keeps its exact bits
    }
    double v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() || t.empty())
        throw UsageError(fmt::format(
            "{}: '{}' is not a number (decimal, hex float, inf, nan or 0x bits)", option, t));
    return v;
}

std::array<double, 4> parseVector(const std::string& text, const std::string& option) {
    std::array<double, 4> v{0, 0, 0, 1};
    std::stringstream ss(text);
    std::string part;
    size_t n = 0;
    while (std::getline(ss, part, ',')) {
        if (n == 4) throw UsageError(fmt::format("{}: more than four components", option));
        v[n++] = parseComponent(part, option);
    }
    if (n == 0) throw UsageError(fmt::format("{}: no components given", option));
    return v;
}

std::optional<int> parseIndex(const std::string& s) {
    int v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || s.empty()) return std::nullopt;
    return v;
}

// "X[n]" → n (or nullopt if `s` does not have that shape).
std::optional<int> bracketed(const std::string& s, const std::string& prefix) {
    if (s.size() < prefix.size() + 3 || s.compare(0, prefix.size() + 1, prefix + "[") != 0 ||
        s.back() != ']')
        return std::nullopt;
    return parseIndex(s.substr(prefix.size() + 1, s.size() - prefix.size() - 2));
}

// Splits "NAME=VALUE".
std::pair<std::string, std::string> splitAssign(const std::string& s, const std::string& opt) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError(fmt::format("{} '{}': expected NAME=x,y,z,w", opt, s));
    return {trim(s.substr(0, eq)), s.substr(eq + 1)};
}

std::string readFile(const std::string& path, const char* what) {
    requireInputFile(path, fmt::format("a {} file", what));
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(FileLoc(path), fmt::format("cannot open the {} file", what));
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string hexBits(double v, bool f64) {
    return f64 ? fmt::format("0x{:016x}", raster::f64Bits(v))
               : fmt::format("0x{:08x}", raster::f32Bits(raster::narrowF64(v)));
}

nlohmann::json jsonNumber(double v) {
    if (v != v) return raster::f64Bits(v) >> 63 ? "-nan" : "nan";
    if (v == std::numeric_limits<double>::infinity()) return "inf";
    if (v == -std::numeric_limits<double>::infinity()) return "-inf";
    return v;
}

void addRegisterJson(nlohmann::json& j, const RegisterRows& rows, const ValueFormat& bitsOf) {
    nlohmann::json outputs = nlohmann::json::object(), bits = nlohmann::json::object();
    for (const auto& [name, values] : rows) {
        nlohmann::json a = nlohmann::json::array(), b = nlohmann::json::array();
        for (double x : values) {
            a.push_back(jsonNumber(x));
            b.push_back(bitsOf(x));
        }
        outputs[name] = a;
        bits[name] = b;
    }
    j["outputs"] = outputs;
    j["bits"] = bits;
}

void printRegisterRows(const RegisterRows& rows, size_t width, const ValueFormat& numberOf,
                       const ValueFormat& bitsOf) {
    for (const auto& [name, values] : rows) {
        std::string nums, hex;
        for (double x : values) {
            nums += fmt::format(" {:>15}", numberOf(x));
            hex += ' ';  // (not `" " + bitsOf(x)`: GCC 12 -Wrestrict false positive)
            hex += bitsOf(x);
        }
        std::printf("%-*s%s  |%s\n", static_cast<int>(width), name.c_str(), nums.c_str(),
                    hex.c_str());
    }
}

}  // namespace tetrast::cli
