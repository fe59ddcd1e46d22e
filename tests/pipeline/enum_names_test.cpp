// The name tables of pipeline's enums: one name per enumerator, in order, each parsing back
// (tests/enum_check.h), and the profile knobs spelt by a table accept exactly its names.
#include <gtest/gtest.h>

#include "core/error.h"
#include "enum_check.h"
#include "pipeline/combiners.h"
#include "pipeline/fixed_function.h"
#include "pipeline/knobs.h"
#include "pipeline/profile.h"
#include "pipeline/texture_shader.h"

namespace tetrast::pipeline {
namespace {

using test::checkEnumNames;

TEST(PipelineEnumNames, EveryEnumeratorHasItsName) {
    checkEnumNames(kCombRegNames, {{"Constant0", "CONSTANT_COLOR0"},
                                   {"Constant1", "CONSTANT_COLOR1"},
                                   {"Primary", "PRIMARY_COLOR"},
                                   {"Secondary", "SECONDARY_COLOR"},
                                   {"EfProduct", "E_TIMES_F"},
                                   {"Spare0PlusSecondary", "SPARE0_PLUS_SECONDARY_COLOR"}});
    // nvparse's register names (rc1.0_tokens.l).
    checkEnumNames(kCombRegNvparseNames, {{"Constant0", "const0"},
                                          {"Constant1", "const1"},
                                          {"Primary", "col0"},
                                          {"Secondary", "col1"},
                                          {"Texture0", "tex0"},
                                          {"Texture1", "tex1"},
                                          {"Texture2", "tex2"},
                                          {"Texture3", "tex3"},
                                          {"EfProduct", "final_product"},
                                          {"Spare0PlusSecondary", "color_sum"}});
    checkEnumNames(kCombMappingNames);
    checkEnumNames(kCombUsageNames);
    checkEnumNames(kCombRoundNames);
    checkEnumNames(kTexEnvModeNames);
    checkEnumNames(kTsDotMappingNames);
    checkEnumNames(kTsResultTypeNames);
    checkEnumNames(kFpArithNames);
}

// fp.arith, fp.fastest, combiner.round, color.tie, tex.upload_round, blend.float and fb.color
// take their choices from the tables: every name sets its enumerator and reads back.
TEST(PipelineEnumNames, KnobsAcceptEveryTableName) {
    Profile p = Profile::gf3();
    for (size_t i = 0; i < kFpArithNames.size(); ++i) {
        const FpArith a = kFpArithNames.value(i);
        p.setKnob("fp.arith", fpArithName(a));
        EXPECT_EQ(p.fp.arith, a);
        EXPECT_EQ(p.knob("fp.arith"), fpArithName(a));
    }
    for (size_t i = 0; i < kCombRoundNames.size(); ++i) {
        p.setKnob("combiner.round", kCombRoundNames.name(kCombRoundNames.value(i)));
        EXPECT_EQ(p.combiner.round, kCombRoundNames.value(i));
    }
    for (size_t i = 0; i < raster::kColorFormatNames.size(); ++i) {
        const raster::ColorFormat f = raster::kColorFormatNames.value(i);
        p.setKnob("fb.color", raster::toString(f));
        EXPECT_EQ(p.fb.color, f);
    }
    for (size_t i = 0; i < raster::kFixRoundNames.size(); ++i) {
        const raster::FixRound r = raster::kFixRoundNames.value(i);
        p.setKnob("color.tie", raster::toString(r));
        p.setKnob("tex.upload_round", raster::toString(r));
        EXPECT_EQ(p.color.tie, r);
        EXPECT_EQ(p.tex.uploadRound, r);
    }
    for (size_t i = 0; i < raster::kFloatBlendNames.size(); ++i) {
        const raster::FloatBlend b = raster::kFloatBlendNames.value(i);
        p.setKnob("blend.float", raster::toString(b));
        EXPECT_EQ(p.blend.floatBlend, b);
    }
    EXPECT_THROW(p.setKnob("fb.color", "rgba4"), InputError);
}

}  // namespace
}  // namespace tetrast::pipeline
