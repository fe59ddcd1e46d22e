// Checks of an EnumNames table (core/enum_names.h) against the enum itself. The enumerators
// are found without the table: the compiler spells a template argument of enum type as
// `Enum::Name` when the value is an enumerator and as `(Enum)7` when it is not (GCC and Clang
// both do), so every value 0..255 is tested.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <map>
#include <string>
#include <string_view>
#include <utility>

#include "core/enum_names.h"

namespace tetrast::test {

template <auto V>
constexpr std::string_view prettyName() {
    return __PRETTY_FUNCTION__;
}

// The identifier of enumerator V ("LEqual"), or "" if V is no enumerator of its type.
template <auto V>
constexpr std::string_view enumeratorIdentifier() {
    std::string_view s = prettyName<V>();
    const size_t at = s.find("V = ");
    if (at == std::string_view::npos) return {};
    s.remove_prefix(at + 4);
    if (s.empty() || s.front() == '(') return {};
    s = s.substr(0, s.find_first_of(";]"));
    const size_t colons = s.rfind("::");
    return colons == std::string_view::npos ? s : s.substr(colons + 2);
}

template <typename E, size_t... I>
constexpr std::array<std::string_view, sizeof...(I)> identifiers(std::index_sequence<I...>) {
    return {enumeratorIdentifier<static_cast<E>(I)>()...};
}

// Lower case, letters and digits only: "ONE_MINUS_SRC_ALPHA" and "OneMinusSrcAlpha" agree.
inline std::string folded(std::string_view s) {
    std::string f;
    for (char c : s)
        if (std::isalnum(static_cast<unsigned char>(c)))
            f += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return f;
}

// Every enumerator of E has a name and every name an enumerator (the values 0..255 that are
// enumerators are exactly 0..N-1); each name parses back to its enumerator, an unknown name
// and a value past the table give nothing / "?". The order is checked against the
// identifiers: name i must fold to enumerator i's identifier (a trailing "nv" suffix allowed),
// unless `spelt` gives the spelling for that identifier (a spec name that differs).
template <typename E, size_t N>
void checkEnumNames(const EnumNames<E, N>& names,
                    const std::map<std::string_view, std::string_view>& spelt = {}) {
    static_assert(N <= 256);
    constexpr auto ids = identifiers<E>(std::make_index_sequence<256>());
    size_t used = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
        SCOPED_TRACE("value " + std::to_string(i));
        EXPECT_EQ(!ids[i].empty(), i < N)
            << "an enumerator without a name, or a name past the enum";
        if (i >= N) {
            EXPECT_STREQ(names.name(static_cast<E>(i)), "?");
            continue;
        }
        const E e = static_cast<E>(i);
        const std::string_view name = names.name(e);
        EXPECT_EQ(names.parse(name), e) << name;
        const auto it = spelt.find(ids[i]);
        if (it != spelt.end()) {
            ++used;
            EXPECT_EQ(name, it->second) << ids[i];
        } else {
            const std::string id = folded(ids[i]), n = folded(name);
            EXPECT_TRUE(n == id || n == id + "nv") << ids[i] << " is named " << name;
        }
    }
    EXPECT_FALSE(names.parse("").has_value());
    EXPECT_FALSE(names.parse("no such name").has_value());
    EXPECT_EQ(used, spelt.size()) << "a spelling for an identifier the enum does not have";
}

}  // namespace tetrast::test
