// Errors and checks shared by every module.
// InputError: the user gave something wrong (file, line or element, the bad value, what was
// expected). UnsupportedError: a hardware feature or option we do not emulate; raised when
// state is derived, never approximated. CHECK macros are always on and print both values.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace tetrast {

// Where in the user's input something went wrong.
struct FileLoc {
    std::string file;                // may be empty (e.g. a generated mesh)
    std::optional<int64_t> line;     // 1-based text line
    std::optional<int64_t> element;  // element index (tet, point, cell, byte offset)
    std::string elementKind = "element";

    FileLoc() = default;
    explicit FileLoc(std::string f) : file(std::move(f)) {}
    FileLoc(std::string f, std::optional<int64_t> ln, std::optional<int64_t> el = std::nullopt,
            std::string kind = "element")
        : file(std::move(f)), line(ln), element(el), elementKind(std::move(kind)) {}
    static FileLoc at(std::string f, int64_t ln) { return FileLoc(std::move(f), ln); }
    static FileLoc elem(std::string f, std::string kind, int64_t index) {
        return FileLoc(std::move(f), std::nullopt, index, std::move(kind));
    }

    std::string str() const;
};

class Error : public std::runtime_error {
  public:
    explicit Error(const std::string& msg) : std::runtime_error(msg) {}
};

// Bad user input. what() is "FILE:LINE: message" (or "FILE: element N: message").
class InputError : public Error {
  public:
    InputError(FileLoc loc, const std::string& msg)
        : Error(format(loc, msg)), loc_(std::move(loc)), message_(msg) {}
    explicit InputError(const std::string& msg) : Error(msg), message_(msg) {}

    const FileLoc& loc() const { return loc_; }
    const std::string& message() const { return message_; }

  private:
    static std::string format(const FileLoc& loc, const std::string& msg);
    FileLoc loc_;
    std::string message_;
};

// A command-line usage error (exit code 2).
class UsageError : public Error {
  public:
    explicit UsageError(const std::string& msg) : Error(msg) {}
};

// An emulated feature that is not implemented; fails when state is derived.
class UnsupportedError : public Error {
  public:
    explicit UnsupportedError(const std::string& what) : Error("unsupported: " + what) {}
    // "FILE:LINE: unsupported: what" for a feature of an input file.
    UnsupportedError(const FileLoc& loc, const std::string& what)
        : Error(loc.str() + ": unsupported: " + what) {}
};

[[noreturn]] void checkFailed(const char* file, int line, const std::string& what);

namespace detail {
template <typename T>
std::string showValue(const T& v) {
    std::ostringstream os;
    if constexpr (requires { os << v; }) {
        os << v;
    } else {
        os << "<value>";
    }
    return os.str();
}
}  // namespace detail

}  // namespace tetrast

#define TETRAST_CHECK(cond)                                             \
    do {                                                                \
        if (!(cond)) ::tetrast::checkFailed(__FILE__, __LINE__, #cond); \
    } while (0)

#define TETRAST_CHECK_OP(a, op, b)                                                         \
    do {                                                                                   \
        const auto& tetrast_a_ = (a);                                                      \
        const auto& tetrast_b_ = (b);                                                      \
        if (!(tetrast_a_ op tetrast_b_))                                                   \
            ::tetrast::checkFailed(__FILE__, __LINE__,                                     \
                                   std::string(#a " " #op " " #b " (") +                   \
                                       ::tetrast::detail::showValue(tetrast_a_) + " vs " + \
                                       ::tetrast::detail::showValue(tetrast_b_) + ")");    \
    } while (0)

#define TETRAST_CHECK_EQ(a, b) TETRAST_CHECK_OP(a, ==, b)
#define TETRAST_CHECK_LT(a, b) TETRAST_CHECK_OP(a, <, b)
#define TETRAST_CHECK_LE(a, b) TETRAST_CHECK_OP(a, <=, b)

#ifdef NDEBUG
#define TETRAST_DCHECK(cond) ((void)0)
#else
#define TETRAST_DCHECK(cond) TETRAST_CHECK(cond)
#endif

#define TETRAST_UNSUPPORTED(what) throw ::tetrast::UnsupportedError(what)
#define TETRAST_UNSUPPORTED_AT(loc, what) throw ::tetrast::UnsupportedError(loc, what)
#define TETRAST_UNREACHABLE() ::tetrast::checkFailed(__FILE__, __LINE__, "unreachable")
