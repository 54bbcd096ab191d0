// The jobs panel's time-left estimate (ui/time_left.hpp) on made-up progress: a linear job, a
// jump of the fraction, a stall; never shown too early, never "0.0 s" while running.
#include <cmath>

#include <gtest/gtest.h>

#include "ui/time_left.hpp"

namespace {

using tt::ui::TimeLeftEstimator;

TEST(TimeLeft, NothingBeforeFivePercentAndThreeSeconds) {
  TimeLeftEstimator slow;
  slow.add(10, 0.01);  // 10 s in, 1% done
  EXPECT_FALSE(slow.remaining_s(10).has_value());
  TimeLeftEstimator fast;
  fast.add(1.0, 0.4);  // 40% after one second: too early to say
  EXPECT_FALSE(fast.remaining_s(1.0).has_value());
  fast.add(3.0, 0.6);
  ASSERT_TRUE(fast.remaining_s(3.0).has_value());
  EXPECT_NEAR(*fast.remaining_s(3.0), 2.0, 1e-9);  // 3 s x 0.4 / 0.6
}

TEST(TimeLeft, DecreasesSteadilyOnALinearJob) {
  const double T = 60;
  TimeLeftEstimator e;
  double last = 1e9;
  int shown = 0;
  for (int i = 1; 0.2 * i < T; ++i) {
    const double t = 0.2 * i;
    e.add(t, t / T);
    const auto r = e.remaining_s(t);
    if (i < 15) {  // before 3 s
      EXPECT_FALSE(r.has_value()) << t;
      continue;
    }
    ASSERT_TRUE(r.has_value()) << t;
    ++shown;
    EXPECT_NEAR(*r, std::max(1.0, T - t), 0.05) << t;
    EXPECT_GE(*r, 1.0);  // never "0.0 s left" while running
    if (T - t > 1.2) {
      EXPECT_LT(*r, last) << t;
    }
    last = *r;
  }
  EXPECT_GT(shown, 280);
}

TEST(TimeLeft, AJumpOfTheFractionMovesTheEstimateGraduallyAndCloserToTheTruth) {
  // 60 s of work at a steady rate, but at t = 20 s a stage worth 20% turns out done already
  // (reused): the job ends at t = 48 s.
  const double T = 60;
  TimeLeftEstimator e;
  for (int i = 1; i < 100; ++i) e.add(0.2 * i, 0.2 * i / T);
  const double before = *e.remaining_s(19.8);
  double last = before, just_after = 0;
  for (int i = 0; i < 50; ++i) {
    const double t = 20 + 0.2 * i;
    const double f = t / T + 0.2;
    e.add(t, f);
    const double r = *e.remaining_s(t);
    if (i == 0) just_after = r;
    const double truth = 48 - t, raw = t * (1 - f) / f;  // the plain elapsed x (1 - f) / f
    EXPECT_LT(r, last + 1e-9) << t;                        // still counting down
    EXPECT_GT(r, raw) << t;                                // not the raw estimate's plunge ...
    EXPECT_LT(std::abs(r - truth), std::abs(raw - truth)) << t;  // ... which is further off
    last = r;
  }
  EXPECT_LT(before - just_after, before * 0.35);  // the jump itself: (1 - f) only, not the rate
}

TEST(TimeLeft, AStallRaisesTheEstimateSlowlyAndItRecovers) {
  const double T = 60;
  TimeLeftEstimator e;
  for (int i = 1; i <= 150; ++i) e.add(0.2 * i, 0.2 * i / T);
  const double at_stall = *e.remaining_s(30);
  EXPECT_NEAR(at_stall, 30, 0.1);
  // 10 s without progress: half of it reported (the same fraction again), half only asked.
  double last = at_stall;
  for (int i = 1; i <= 50; ++i) {
    const double t = 30 + 0.2 * i;
    if (i < 25) e.add(t, 0.5);
    const double r = *e.remaining_s(t), raw = t * 0.5 / 0.5;
    EXPECT_GE(r, last - 1e-9) << t;             // no progress: not less left
    EXPECT_LE(r, raw) << t;                     // but smoothed: below the raw estimate
    EXPECT_LE(r - at_stall, t - 30 + 1e-9) << t;  // rising no faster than the stall lasts
    last = r;
  }
  // Work resumes at the old rate: within two seconds the estimate counts down again.
  double prev = *e.remaining_s(40);
  int falling = 0;
  for (int i = 1; i < 10; ++i) {
    const double t = 40 + 0.2 * i;
    e.add(t, 0.5 + (t - 40) / T);
    const double r = *e.remaining_s(t);
    falling += r < prev;
    prev = r;
  }
  EXPECT_GE(falling, 7);
}

TEST(TimeLeft, NeverBelowOneSecondWhileRunning) {
  TimeLeftEstimator e;
  e.add(10, 0.5);
  e.add(19.99, 0.9999);
  EXPECT_GE(*e.remaining_s(19.99), 1.0);
  e.add(30, 0.2);  // a smaller fraction is taken as the largest so far
  EXPECT_GE(*e.remaining_s(30), 1.0);
  EXPECT_LT(*e.remaining_s(30), 5.0);
}

TEST(TimeLeft, TextIsRoundedToReadableUnits) {
  using tt::ui::time_left_text;
  EXPECT_EQ(time_left_text(0.0), "a few seconds left");
  EXPECT_EQ(time_left_text(9.4), "a few seconds left");
  EXPECT_EQ(time_left_text(12), "about 10 s left");
  EXPECT_EQ(time_left_text(42), "about 40 s left");
  EXPECT_EQ(time_left_text(58), "about 1 min left");
  EXPECT_EQ(time_left_text(100), "about 2 min left");
  EXPECT_EQ(time_left_text(59 * 60), "about 59 min left");
  EXPECT_EQ(time_left_text(4800), "about 1 h 20 min left");
  EXPECT_EQ(time_left_text(7300), "about 2 h left");
}

}  // namespace
