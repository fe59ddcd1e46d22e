// The name tables of raster's enums: one name per enumerator, in order, each parsing back
// (tests/enum_check.h). Where the name is a GL or knob spelling other than the identifier,
// the spelling is given here.
#include <gtest/gtest.h>

#include "enum_check.h"
#include "raster/formats.h"
#include "raster/fragment_ops.h"
#include "raster/framebuffer.h"
#include "raster/texture.h"

namespace tetrast::raster {
namespace {

using test::checkEnumNames;

TEST(RasterEnumNames, EveryEnumeratorHasItsName) {
    checkEnumNames(kFixRoundNames, {{"NearestHalfUp", "half_up"}, {"NearestEven", "even"}});
    checkEnumNames(kCompareFuncNames);
    checkEnumNames(kBlendEquationNames, {{"Add", "FUNC_ADD"},
                                         {"Subtract", "FUNC_SUBTRACT"},
                                         {"ReverseSubtract", "FUNC_REVERSE_SUBTRACT"}});
    checkEnumNames(kBlendFactorNames);
    checkEnumNames(kFloatBlendNames);
    checkEnumNames(kColorFormatNames);
    checkEnumNames(kTexFormatNames, {{"LA8", "LUMINANCE8_ALPHA8"},
                                     {"L8", "LUMINANCE8"},
                                     {"A8", "ALPHA8"},
                                     {"I8", "INTENSITY8"}});
    checkEnumNames(kWrapModeNames);
    checkEnumNames(kTexFilterNames);
    checkEnumNames(kQuadPathNames);
}

TEST(RasterEnumNames, ToStringUsesTheTables) {
    EXPECT_STREQ(toString(CompareFunc::LEqual), "LEQUAL");
    EXPECT_STREQ(toString(BlendFactor::OneMinusSrcAlpha), "ONE_MINUS_SRC_ALPHA");
    EXPECT_STREQ(toString(ColorFormat::RGBA16F), "rgba16f");
    EXPECT_STREQ(toString(TexFormat::DSDT8_MAG8_INTENSITY8), "DSDT8_MAG8_INTENSITY8");
    EXPECT_STREQ(toString(QuadPath::SwitchLinearFixed), "switch:linear-fixed");
    EXPECT_STREQ(toString(static_cast<WrapMode>(200)), "?");
}

}  // namespace
}  // namespace tetrast::raster
