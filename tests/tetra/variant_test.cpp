#include "tetra/variant.h"

#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"

namespace tetrast::tetra {
namespace {

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

TEST(Variant, DefaultsComeFromTheRegistry) {
    Variant v;
    EXPECT_EQ(v.algorithm(), "pt");
    EXPECT_EQ(v.method(), "preint");
    EXPECT_EQ(v.get("lut"), "auto");  // rgba8, or float on the exact profile
    EXPECT_EQ(v.getInt("lut_size"), 256);
    EXPECT_EQ(v.get("sort"), "auto");
}

TEST(Variant, JsonAndAssignmentsAreValidated) {
    Variant v = Variant::fromJson(
        {{"algorithm", "pt"}, {"method", "kraus"}, {"lut_scale", "uniform"}, {"lut_size", 64}});
    EXPECT_EQ(v.get("lut_scale"), "uniform");
    EXPECT_EQ(v.getInt("lut_size"), 64);
    v.setAssignment("sort=mpvonc");
    EXPECT_EQ(v.get("sort"), "mpvonc");
    // Switching method keeps shared knobs, drops the others.
    v.set("method", "classic");
    EXPECT_EQ(v.get("sort"), "mpvonc");
    EXPECT_EQ(v.values().count("lut"), 0u);
}

TEST(Variant, ErrorsListWhatIsAllowed) {
    Variant v;
    EXPECT_NE(errorOf([&] { v.set("lut", "rgba9"); }).find("auto | rgba8 | float"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { v.set("lutt", "rgba8"); }).find("lut_scale"), std::string::npos);
    EXPECT_NE(errorOf([&] { v.set("method", "kraus2"); }).find("pt/classic"), std::string::npos);
    EXPECT_NE(errorOf([&] { v.set("lut_size", "3000"); }).find("[2, 1024]"), std::string::npos);
    EXPECT_NE(errorOf([&] { v.set("lut_size", "12abc"); }).find("expected"), std::string::npos);
    EXPECT_NE(errorOf([&] { v.setAssignment("novalue"); }).find("name=value"), std::string::npos);
    EXPECT_FALSE(variantHelp().empty());
}

}  // namespace
}  // namespace tetrast::tetra
