// EnumNames — the names of a scoped enum's enumerators, one constexpr table that serves both
// toString and parsing, so that each spelling is written once. The enum's enumerators must be
// 0, 1, ..., N-1 in declaration order; name i belongs to enumerator i:
//
//     enum class Wrap : uint8_t { Repeat, Clamp };
//     inline constexpr auto kWrapNames = enumNames<Wrap>({"REPEAT", "CLAMP"});
//     kWrapNames.name(Wrap::Clamp) == "CLAMP";  kWrapNames.parse("REPEAT") == Wrap::Repeat
//
// The table is checked when it is built, as a constant expression (a bad table does not
// compile): every name non-empty, no two alike. That there is exactly one name per
// enumerator, in order, is checked by tests that list the enumerators independently of the
// table (tests/enum_check.h).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tetrast {

template <typename E, std::size_t N>
class EnumNames {
  public:
    // The name of v; "?" for a value outside the table (a corrupted or cast value).
    constexpr const char* name(E v) const noexcept {
        const auto i = static_cast<std::size_t>(v);
        return i < N ? names_[i] : "?";
    }
    // The enumerator spelt `text` exactly, or nothing.
    constexpr std::optional<E> parse(std::string_view text) const noexcept {
        for (std::size_t i = 0; i < N; ++i)
            if (text == names_[i]) return static_cast<E>(i);
        return std::nullopt;
    }
    // "a, b, c": the names in order, for messages that list the valid choices.
    std::string list(std::string_view separator = ", ") const {
        std::string s;
        for (const char* n : names_) {
            if (!s.empty()) s += separator;
            s += n;
        }
        return s;
    }
    static constexpr std::size_t size() noexcept { return N; }
    static constexpr E value(std::size_t i) noexcept { return static_cast<E>(i); }

    template <typename F, std::size_t M>
    friend consteval EnumNames<F, M> enumNames(const char* const (&names)[M]);

  private:
    constexpr EnumNames() = default;
    std::array<const char*, N> names_{};
};

// Builds and checks a table: enumNames<E>({"FIRST", "SECOND"}). A violated rule reaches a
// throw, which makes the call not a constant expression: a compile error at the table.
template <typename E, std::size_t N>
consteval EnumNames<E, N> enumNames(const char* const (&names)[N]) {
    EnumNames<E, N> t;
    for (std::size_t i = 0; i < N; ++i) {
        if (names[i] == nullptr || names[i][0] == '\0') throw "enumNames: empty name";
        for (std::size_t j = 0; j < i; ++j)
            if (std::string_view(names[j]) == std::string_view(names[i]))
                throw "enumNames: two enumerators share a name";
        t.names_[i] = names[i];
    }
    return t;
}

}  // namespace tetrast
