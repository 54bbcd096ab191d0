// The plots' axis ticks and the false-colour ramp (ui/plot_widget.hpp): 1-2-5 steps, 3-5 ticks
// on a y axis that covers the data, x ticks inside the data's range, readable labels.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ui/plot_widget.hpp"

namespace {

using tt::ui::AxisTicks;
using tt::ui::nice_ticks;
using tt::ui::tick_label;

// The step is 1, 2 or 5 times a power of ten, and the ticks are whole multiples of it.
void expect_nice(const AxisTicks& t) {
  const double e = std::floor(std::log10(t.step) + 1e-9), m = t.step / std::pow(10.0, e);
  EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9) << t.step;
  for (size_t i = 0; i < t.values.size(); ++i) {
    EXPECT_NEAR(t.values[i] / t.step, std::round(t.values[i] / t.step), 1e-6);
    if (i > 0) {
      EXPECT_NEAR(t.values[i] - t.values[i - 1], t.step, 1e-9 * std::max(1.0, t.step));
    }
  }
}

TEST(NiceTicks, EnergyRangeGetsHalfSteps) {
  const AxisTicks t = nice_ticks(0.4133, 1.345);  // the demo's energy per iteration
  EXPECT_DOUBLE_EQ(t.step, 0.5);
  ASSERT_EQ(t.values.size(), 4u);
  EXPECT_DOUBLE_EQ(t.values.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.values.back(), 1.5);
  EXPECT_EQ(t.decimals, 1);
  EXPECT_EQ(tick_label(t.values[1], t), "0.5");
}

TEST(NiceTicks, YAxisHasThreeToFiveTicksCoveringTheDataForAnyRange) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-6, 6), unit(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    const double scale = std::pow(10.0, exponent(rng));
    const double a = unit(rng) * scale, b = a + std::abs(unit(rng)) * scale + 1e-3 * scale;
    const AxisTicks t = nice_ticks(a, b, 5, true);
    ASSERT_GE(t.values.size(), 3u) << a << " " << b;
    ASSERT_LE(t.values.size(), 5u) << a << " " << b;
    EXPECT_LE(t.lo, a + 1e-9 * scale);
    EXPECT_GE(t.hi, b - 1e-9 * scale);
    EXPECT_DOUBLE_EQ(t.lo, t.values.front());
    EXPECT_DOUBLE_EQ(t.hi, t.values.back());
    expect_nice(t);
    // Neighbouring labels differ: the decimals tell them apart.
    for (size_t k = 1; k < t.values.size(); ++k) EXPECT_NE(tick_label(t.values[k], t), tick_label(t.values[k - 1], t));
  }
}

TEST(NiceTicks, XAxisTicksStayInsideTheFramesAndAreWhole) {
  const AxisTicks t = nice_ticks(0, 29, 8, false, 1);  // 30 frames
  EXPECT_DOUBLE_EQ(t.step, 5);
  EXPECT_EQ(t.values, (std::vector<double>{0, 5, 10, 15, 20, 25}));
  EXPECT_DOUBLE_EQ(t.lo, 0);
  EXPECT_DOUBLE_EQ(t.hi, 29);
  // Four iterations: every one labelled, no half iterations.
  const AxisTicks it = nice_ticks(1, 4, 10, false, 1);
  EXPECT_EQ(it.values, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(tick_label(3, it), "3");
}

TEST(NiceTicks, OneValueGetsARangeAroundIt) {
  const AxisTicks t = nice_ticks(0.9547, 0.9547);
  EXPECT_GE(t.values.size(), 3u);
  EXPECT_LE(t.values.size(), 5u);
  EXPECT_LT(t.lo, 0.9547);
  EXPECT_GT(t.hi, 0.9547);
  const AxisTicks z = nice_ticks(0, 0);
  EXPECT_LT(z.lo, 0);
  EXPECT_GT(z.hi, 0);
}

TEST(NiceTicks, LabelsAreShortAndNeverMinusZero) {
  const AxisTicks t = nice_ticks(-0.3, 0.3);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  for (double v : t.values) EXPECT_NE(tick_label(v, t), "-0.0");
  EXPECT_EQ(tick_label(-1e-17, t), "0.0");
  const AxisTicks big = nice_ticks(1200, 4800);
  EXPECT_EQ(big.decimals, 0);
  EXPECT_EQ(tick_label(2000, big), "2000");
  const AxisTicks small = nice_ticks(0.003958, 0.008221);  // E_sil per frame
  EXPECT_DOUBLE_EQ(small.step, 0.002);
  EXPECT_EQ(tick_label(0.004, small), "0.004");
}

TEST(ColourRamp, RunsFromDarkBlueToRedAndClamps) {
  const auto lo = tt::ui::colour_ramp(0), hi = tt::ui::colour_ramp(1);
  EXPECT_GT(lo[2], lo[0]);  // blue
  EXPECT_GT(hi[0], 200);    // red
  EXPECT_LT(hi[2], 60);
  EXPECT_EQ(tt::ui::colour_ramp(-3), lo);
  EXPECT_EQ(tt::ui::colour_ramp(7), hi);
}

}  // namespace
