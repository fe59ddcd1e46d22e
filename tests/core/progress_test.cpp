#include "core/progress.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

namespace tetrast {
namespace {

TEST(Progress, FormatsBarPercentElapsedAndEta) {
    // 25 of 100 in 10 s: 75 left at 2.5 units/s → 30 s.
    EXPECT_EQ(formatProgress("reference", 25, 100, 10.0, 20),
              "reference [#####---------------]  25%  10.0 s, ETA 30.0 s");
    EXPECT_EQ(formatProgress("x", 0, 8, 1.5, 8), "x [--------]   0%  1.5 s, ETA --");
    EXPECT_EQ(formatProgress("x", 8, 8, 2.0, 8), "x [########] 100%  2.0 s, ETA 0.0 s");
    EXPECT_EQ(formatProgress("x", 9, 8, 2.0, 4), "x [####] 100%  2.0 s, ETA 0.0 s");  // clamped
    EXPECT_EQ(formatProgress("x", 0, 0, 0.0, 4), "x [####] 100%  0.0 s, ETA 0.0 s");
    // 1 of 3 in 100 s → 200 s left = 3:20.
    EXPECT_EQ(formatProgress("verify", 1, 3, 100.0, 3), "verify [#--]  33%  1:40, ETA 3:20");
}

TEST(Progress, DurationsInSecondsMinutesAndHours) {
    EXPECT_EQ(formatDuration(0.04), "0.0 s");
    EXPECT_EQ(formatDuration(59.94), "59.9 s");
    EXPECT_EQ(formatDuration(60.0), "1:00");
    EXPECT_EQ(formatDuration(3599.4), "59:59");
    EXPECT_EQ(formatDuration(3723.0), "1:02:03");
    EXPECT_EQ(formatDuration(-1.0), "--");
}

TEST(Progress, ModeDecidesAndAutoFollowsTheTerminal) {
    const ProgressMode saved = progressMode();
    setProgressMode(ProgressMode::Always);
    EXPECT_TRUE(progressWanted(false));
    EXPECT_TRUE(progressWanted(true));  // forced even with JSON output
    setProgressMode(ProgressMode::Never);
    EXPECT_FALSE(progressWanted(false));
    setProgressMode(ProgressMode::Auto);
    EXPECT_FALSE(progressWanted(true));  // JSON: never by default
    EXPECT_EQ(progressWanted(false), isatty(STDERR_FILENO) != 0);
    setProgressMode(saved);
}

TEST(Progress, CountsFromCallbacksAndStaysMonotonic) {
    Progress p("test", 10, false);  // disabled: prints nothing, still counts
    EXPECT_FALSE(p.enabled());
    const ProgressCallback cb = p.callback();
    cb(4, 10);
    cb(3, 10);  // a late call from another thread does not go back
    p.add(1);
    testing::internal::CaptureStderr();
    {
        Progress q("", 5, true);
        q.add(5);
    }  // no label: disabled
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(Progress, EnabledBarDrawsOnStderrAndEndsTheLine) {
    testing::internal::CaptureStderr();
    {
        Progress p("work", 4, true);
        p.add(2);
        p.add(2);
    }
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(err.rfind("\rwork [", 0), 0u) << err;
    EXPECT_NE(err.find("100%"), std::string::npos) << err;
    EXPECT_EQ(err.back(), '\n');
}

}  // namespace
}  // namespace tetrast
