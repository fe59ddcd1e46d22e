// core/enum_names.h: one table gives names and parses them; OpticalModel's table covers the
// enum (tests/enum_check.h finds the enumerators without the table).
#include "core/enum_names.h"

#include <gtest/gtest.h>

#include <cstdint>

#include "core/error.h"
#include "core/optical_model.h"
#include "enum_check.h"

namespace tetrast {
namespace {

enum class Fruit : uint8_t { Apple, Pear, Quince };
constexpr auto kFruitNames = enumNames<Fruit>({"apple", "pear", "quince"});

// Evaluated by the compiler: the table is usable in constant expressions.
static_assert(kFruitNames.size() == 3);
static_assert(kFruitNames.parse("pear") == Fruit::Pear);
static_assert(!kFruitNames.parse("Pear").has_value());  // exact spelling only
static_assert(std::string_view(kFruitNames.name(Fruit::Quince)) == "quince");

TEST(EnumNames, NamesParseAndList) {
    EXPECT_STREQ(kFruitNames.name(Fruit::Apple), "apple");
    EXPECT_STREQ(kFruitNames.name(static_cast<Fruit>(3)), "?");
    EXPECT_STREQ(kFruitNames.name(static_cast<Fruit>(255)), "?");
    EXPECT_EQ(kFruitNames.parse("quince"), Fruit::Quince);
    EXPECT_FALSE(kFruitNames.parse("apple ").has_value());
    EXPECT_EQ(kFruitNames.list(), "apple, pear, quince");
    EXPECT_EQ(kFruitNames.list(" | "), "apple | pear | quince");
    EXPECT_EQ(kFruitNames.value(2), Fruit::Quince);
    test::checkEnumNames(kFruitNames);
}

TEST(EnumNames, OpticalModelTableCoversTheEnum) {
    test::checkEnumNames(kOpticalModelNames, {{"EmissionAbsorption", "emission_absorption"}});
    EXPECT_EQ(toString(OpticalModel::Mip), "mip");
    EXPECT_EQ(parseOpticalModel("emission"), OpticalModel::Emission);
    try {
        parseOpticalModel("glow");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_STREQ(e.what(),
                     "unknown optical model 'glow' (expected one of: emission_absorption, "
                     "emission, absorption, mip, isosurface)");
    }
}

}  // namespace
}  // namespace tetrast
