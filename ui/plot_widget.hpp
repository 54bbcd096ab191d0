#pragma once
// Plots with real axes and colour bars, drawn with ImDrawList: ImGui 1.86 has only PlotLines
// sparklines and Debian 12 has no implot. The tick choice is a pure function, tested alone.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <imgui.h>

namespace tt::ui {

/// An axis's ticks, 1, 2 or 5 x 10^k apart.
struct AxisTicks {
  double lo = 0, hi = 1;       // the axis range (grown to whole steps when asked)
  double step = 1;
  std::vector<double> values;  // ascending, within [lo, hi]
  int decimals = 0;            // digits after the point that tell neighbouring ticks apart
};

/// Ticks for data in [lo, hi]: the smallest 1-2-5 step (at least `min_step`) that gives at most
/// `max_ticks`. With `extend` the range grows to whole steps (a y axis: then 3..max_ticks ticks
/// for max_ticks >= 5); without, the range stays and the ticks lie inside it (an x axis that ends
/// at the data). An empty or reversed range is widened around its value.
AxisTicks nice_ticks(double lo, double hi, int max_ticks = 5, bool extend = true, double min_step = 0);

/// A tick's label with the ticks' decimals ("0.25", "1200", "-0.5").
std::string tick_label(double v, const AxisTicks& t);

/// A line plot with axes: y ticks (3-5, labelled), x ticks and title, the value under the mouse.
struct LinePlot {
  std::string id;       // ImGui id, unique in the window
  std::string y_title;  // shown above the plot, with its unit: "E_sil (share of image pixels)"
  std::string x_title;  // shown under the x ticks: "iteration", "frame"
  const float* y = nullptr;
  int count = 0;
  double x0 = 0, dx = 1;  // the x of sample i is x0 + i dx
  float height = 140;     // the whole widget, titles included
};
/// What a drawn plot showed: its ticks, its data area on screen and the sample under the mouse.
struct PlotDrawn {
  AxisTicks x, y;
  ImVec2 a, b;              // the data area's top left and bottom right (screen pixels)
  double x_lo = 0, x_hi = 1;  // the x range across it
  int hovered = -1;         // the sample under the mouse, -1 when not hovered
  /// The screen x of a data x.
  float screen_x(double x) const { return a.x + static_cast<float>((x - x_lo) / (x_hi - x_lo)) * (b.x - a.x); }
};
PlotDrawn draw_line_plot(const LinePlot& p);

/// The 3D view's false-colour ramp for 0..1: dark blue, cyan, green, yellow, red.
std::array<std::uint8_t, 3> colour_ramp(float x);

/// A vertical colour bar of colour_ramp (bottom 0, top 1) in the rectangle at `p0` of `size`,
/// labelled with ticks from `lo` to `hi` in `unit` on its right and `title` above it. With
/// `hi_open` the top label reads ">= hi" (values above are drawn in the top colour).
struct ColourBar {
  std::string title, unit;
  double lo = 0, hi = 1;
  bool hi_open = false;
};
/// The size the bar needs with its title and labels (call inside an ImGui frame).
ImVec2 colour_bar_size(const ColourBar& bar);
void draw_colour_bar(ImDrawList* dl, ImVec2 p0, ImVec2 size, const ColourBar& bar);

}  // namespace tt::ui
