// Argument parsing and number printing shared by the `tetrast eval ...` subcommands
// (eval vp, eval texshader, ...). Usage errors name the option; numbers print with their
// binary32/binary64 bit patterns.
#pragma once

#include <array>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tetrast::cli {

std::string trim(std::string s);
// A decimal number, hex float (-0x1p-60), inf/-inf/nan, or a binary32 bit pattern
// (0x3f800000). UsageError naming `option` otherwise.
double parseComponent(const std::string& text, const std::string& option);
// Up to four comma-separated components; missing ones default to (0, 0, 0, 1).
std::array<double, 4> parseVector(const std::string& text, const std::string& option);
// A non-negative decimal integer, or nullopt.
std::optional<int> parseIndex(const std::string& s);
// "X[n]" → n (or nullopt if `s` does not have that shape).
std::optional<int> bracketed(const std::string& s, const std::string& prefix);
// Splits "NAME=VALUE" (UsageError naming `opt` if there is no NAME=).
std::pair<std::string, std::string> splitAssign(const std::string& s, const std::string& opt);
// Whole file; InputError "FILE: cannot open the <what> file".
std::string readFile(const std::string& path, const char* what);
// 0x%08x of the binary32 value (f64 = false) or 0x%016x of the binary64 value.
std::string hexBits(double v, bool f64);
// A JSON number, or "nan"/"-nan"/"inf"/"-inf" strings.
nlohmann::json jsonNumber(double v);

// The registers an `eval` subcommand reports: name → values, printed as numbers and as the
// bit patterns of the register format (which `bitsOf` renders).
using RegisterRows = std::vector<std::pair<std::string, std::vector<double>>>;
using ValueFormat = std::function<std::string(double)>;
// Sets j["outputs"][name] = [numbers] and j["bits"][name] = [bitsOf(x)].
void addRegisterJson(nlohmann::json& j, const RegisterRows& rows, const ValueFormat& bitsOf);
// One line per register: the name left-aligned in `width` columns, each value by `numberOf`
// right-aligned in 15, then "  |" and the bit patterns.
void printRegisterRows(const RegisterRows& rows, size_t width, const ValueFormat& numberOf,
                       const ValueFormat& bitsOf);

}  // namespace tetrast::cli
