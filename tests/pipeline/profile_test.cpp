// Profile presets (docs/pipeline.md §0) and the knob interface: every knob round-trips
// through text, bad names/values are located InputErrors listing what is accepted.
#include "pipeline/profile.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace tetrast::pipeline {
namespace {

TEST(Profile, PresetsFollowTheSemanticsTable) {
    const Profile g = Profile::gf3(), n3 = Profile::nv3x(), n4 = Profile::nv40(),
                  ex = Profile::exact();
    EXPECT_EQ(g.raster.subpixelBits, 4);
    EXPECT_EQ(n3.raster.subpixelBits, 8);
    EXPECT_EQ(n4.raster.subpixelBits, 8);
    EXPECT_EQ(ex.raster.subpixelBits, 16);
    EXPECT_EQ(g.vp.nvArith, VpArith::Binary32Rtz);
    EXPECT_EQ(ex.vp.nvArith, VpArith::Binary64);
    EXPECT_EQ(g.raster.interp, Precision::Binary32);
    EXPECT_EQ(ex.raster.interp, Precision::Binary64);
    EXPECT_EQ(g.raster.colorBits, 8);
    EXPECT_EQ(ex.raster.colorBits, 0);
    EXPECT_EQ(g.ff.transform, Precision::Binary32);
    EXPECT_EQ(ex.ff.transform, Precision::Binary64);
    EXPECT_FALSE(n3.tex.floatLinear);  // NV_float_buffer: float textures NEAREST only
    EXPECT_TRUE(n4.tex.floatLinear);
    EXPECT_EQ(n3.blend.floatBlend, raster::FloatBlend::None);
    EXPECT_EQ(n4.blend.floatBlend, raster::FloatBlend::Half);
    EXPECT_EQ(ex.blend.floatBlend, raster::FloatBlend::All);
    EXPECT_EQ(g.fb.color, raster::ColorFormat::RGBA8);
    EXPECT_EQ(ex.fb.color, raster::ColorFormat::RGBA64F);
    EXPECT_EQ(g.fb.depth, raster::DepthFormat::Fixed24);
    EXPECT_EQ(ex.fb.depth, raster::DepthFormat::Float64);
    EXPECT_EQ(ex.tex.weightBits, 0);
    EXPECT_EQ(g.tex.weightBits, 8);
    EXPECT_FALSE(g.fp.available);  // NV2x: no ARB_fragment_program
    EXPECT_TRUE(n3.fp.available && n4.fp.available && ex.fp.available);
    // Signed decode convention is the same in every profile (docs/pipeline.md §0).
    EXPECT_EQ(g.tex.signedDecode, ex.tex.signedDecode);
    for (const auto& name : Profile::presetNames()) EXPECT_EQ(Profile::preset(name).name, name);
    EXPECT_THROW(Profile::preset("gf4"), InputError);
}

TEST(Profile, EveryKnobRoundTripsAndDiffersSomewhere) {
    const auto& knobs = listKnobs();
    EXPECT_GE(knobs.size(), 20u);
    for (const auto& k : knobs) {
        Profile p = Profile::gf3();
        const std::string v = p.knob(k.name);
        EXPECT_NE(v, "?") << k.name;
        EXPECT_NO_THROW(p.setKnob(k.name, v)) << k.name;
        EXPECT_EQ(p.knob(k.name), v);
        // Every value the knob lists is accepted (enumerated knobs).
        if (k.values.find('|') != std::string::npos) {
            size_t pos = 0;
            while (pos < k.values.size()) {
                size_t bar = k.values.find(" | ", pos);
                const std::string choice =
                    k.values.substr(pos, bar == std::string::npos ? std::string::npos : bar - pos);
                EXPECT_NO_THROW(p.setKnob(k.name, choice)) << k.name << "=" << choice;
                EXPECT_EQ(p.knob(k.name), choice);
                if (bar == std::string::npos) break;
                pos = bar + 3;
            }
        }
    }
    const auto values = Profile::exact().knobValues();
    EXPECT_EQ(values.size(), knobs.size());
}

TEST(Profile, SetKnobChangesTheField) {
    Profile p = Profile::gf3();
    p.setKnob("raster.subpixel_bits", "12");
    EXPECT_EQ(p.raster.subpixelBits, 12);
    p.setKnobAssignment("raster.fill_rule=bottom_right");
    EXPECT_EQ(p.raster.fillRule, raster::FillRule::BottomRight);
    p.setKnob("filter.weight_bits", "5");  // the alias of tex.weight_bits
    EXPECT_EQ(p.tex.weightBits, 5);
    p.setKnob("fb.color", "rgba16f");
    EXPECT_EQ(p.fb.color, raster::ColorFormat::RGBA16F);
    p.setKnob("vp.nv_arith", "binary64");
    EXPECT_EQ(p.vp.nvArith, VpArith::Binary64);
    p.setKnob("raster.interp", "binary64");
    EXPECT_EQ(p.raster.interp, Precision::Binary64);
    p.setKnob("tex.float_linear", "true");
    EXPECT_TRUE(p.tex.floatLinear);
    p.setKnob("color.tie", "even");
    EXPECT_EQ(p.color.tie, raster::FixRound::NearestEven);
}

std::string errorOf(Profile& p, const char* name, const char* value) {
    try {
        p.setKnob(name, value);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

TEST(Profile, BadNamesAndValuesAreClearErrors) {
    Profile p = Profile::gf3();
    const std::string unknown = errorOf(p, "combiner.width", "10");
    EXPECT_NE(unknown.find("unknown knob 'combiner.width'"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("combiner.bits"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("raster.subpixel_bits"), std::string::npos) << unknown;
    for (const char* bad : {"17", "0", "-1", "4x", "", " 4", "four"}) {
        const std::string e = errorOf(p, "raster.subpixel_bits", bad);
        EXPECT_NE(e.find("raster.subpixel_bits"), std::string::npos) << bad;
        EXPECT_NE(e.find("1..16"), std::string::npos) << e;
    }
    const std::string e = errorOf(p, "raster.fill_rule", "topleft");
    EXPECT_NE(e.find("'topleft'"), std::string::npos) << e;
    EXPECT_NE(e.find("top_left | top_right | bottom_left | bottom_right"), std::string::npos) << e;
    EXPECT_EQ(p.raster.subpixelBits, 4);  // failed sets leave the profile unchanged
    EXPECT_THROW(p.setKnobAssignment("raster.subpixel_bits"), InputError);
    EXPECT_THROW(p.setKnobAssignment("=4"), InputError);
    EXPECT_THROW((void)p.knob("nope"), InputError);
}

TEST(Profile, HelpListsEveryKnobWithPresetValues) {
    const std::string h = knobHelp();
    for (const auto& k : listKnobs()) EXPECT_NE(h.find(k.name), std::string::npos) << k.name;
    EXPECT_NE(h.find("raster.subpixel_bits  [1..16]  4 / 8 / 8 / 16"), std::string::npos) << h;
}

}  // namespace
}  // namespace tetrast::pipeline
