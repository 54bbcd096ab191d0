#include "ui/plot_widget.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tt::ui {

namespace {

constexpr double kEps = 1e-9;

// Ticks k*step for whole k: from the first at or below lo to the first at or above hi
// (extended), or those inside [lo, hi].
void tick_range(double lo, double hi, double step, bool extend, long long& k0, long long& k1) {
  if (extend) {
    k0 = static_cast<long long>(std::floor(lo / step + kEps));
    k1 = static_cast<long long>(std::ceil(hi / step - kEps));
  } else {
    k0 = static_cast<long long>(std::ceil(lo / step - kEps));
    k1 = static_cast<long long>(std::floor(hi / step + kEps));
  }
}

ImU32 rgb(const std::array<std::uint8_t, 3>& c) { return IM_COL32(c[0], c[1], c[2], 255); }

}  // namespace

AxisTicks nice_ticks(double lo, double hi, int max_ticks, bool extend, double min_step) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < kEps * std::max(1.0, std::abs(lo))) {  // one value: a range around it
    const double half = std::max(0.5 * min_step, std::abs(lo) > 0 ? 0.1 * std::abs(lo) : 0.5);
    lo -= half, hi += half;
  }
  max_ticks = std::max(2, max_ticks);
  // The 1-2-5 sequence from below range / max_ticks upwards: the first step that fits.
  double base = std::pow(10.0, std::floor(std::log10((hi - lo) / max_ticks)) - 1);
  const double mantissa[3] = {1, 2, 5};
  AxisTicks t;
  long long k0 = 0, k1 = 0;
  for (int i = 0;; i = (i + 1) % 3) {
    t.step = mantissa[i] * base;
    if (i == 2) base *= 10;
    if (t.step < min_step * (1 - kEps)) continue;
    tick_range(lo, hi, t.step, extend, k0, k1);
    if (k1 - k0 + 1 <= max_ticks) break;
  }
  t.lo = extend ? static_cast<double>(k0) * t.step : lo;
  t.hi = extend ? static_cast<double>(k1) * t.step : hi;
  for (long long k = k0; k <= k1; ++k) t.values.push_back(static_cast<double>(k) * t.step);
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(t.step) + kEps)));
  return t;
}

std::string tick_label(double v, const AxisTicks& t) {
  if (std::abs(v) < 1e-6 * t.step) v = 0;  // no "-0"
  char b[48];
  if (t.decimals <= 6 && std::abs(v) < 1e7) {
    std::snprintf(b, sizeof b, "%.*f", t.decimals, v);
  } else {  // very small or large: as many significant digits as the step needs
    const double mag = std::floor(std::log10(std::max(std::abs(v), t.step))), st = std::floor(std::log10(t.step) + kEps);
    std::snprintf(b, sizeof b, "%.*g", std::clamp(static_cast<int>(mag - st) + 1, 1, 15), v);
  }
  return b;
}

std::array<std::uint8_t, 3> colour_ramp(float x) {
  x = std::clamp(x, 0.f, 1.f);
  static const float k[5][3] = {{0.1f, 0.1f, 0.5f}, {0.1f, 0.7f, 0.9f}, {0.2f, 0.85f, 0.3f}, {0.95f, 0.85f, 0.2f}, {0.9f, 0.15f, 0.1f}};
  const float s = x * 4.f;
  const int i = std::min(3, static_cast<int>(s));
  const float f = s - static_cast<float>(i);
  std::array<std::uint8_t, 3> c{};
  for (int j = 0; j < 3; ++j) c[static_cast<size_t>(j)] = static_cast<std::uint8_t>(255.f * (k[i][j] * (1 - f) + k[i + 1][j] * f));
  return c;
}

namespace {

// The plot's screen rectangle and the mapping from data to it.
struct PlotFrame {
  ImVec2 a, b;  // top left, bottom right of the data area
  double x_lo, x_hi, y_lo, y_hi;
  ImVec2 at(double x, double y) const {
    const double fx = x_hi > x_lo ? (x - x_lo) / (x_hi - x_lo) : 0.5;
    const double fy = y_hi > y_lo ? (y - y_lo) / (y_hi - y_lo) : 0.5;
    return ImVec2(a.x + static_cast<float>(fx) * (b.x - a.x), b.y - static_cast<float>(fy) * (b.y - a.y));
  }
};

void draw_axes(ImDrawList* dl, const PlotFrame& f, const AxisTicks& xt, const AxisTicks& yt) {
  const ImU32 grid = ImGui::GetColorU32(ImGuiCol_Border, 0.5f), axis = ImGui::GetColorU32(ImGuiCol_TextDisabled);
  const ImU32 text = ImGui::GetColorU32(ImGuiCol_Text);
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(f.a, f.b, ImGui::GetColorU32(ImGuiCol_FrameBg));
  for (double v : yt.values) {
    const float y = f.at(f.x_lo, v).y;
    dl->AddLine(ImVec2(f.a.x, y), ImVec2(f.b.x, y), grid);
    dl->AddLine(ImVec2(f.a.x - 4, y), ImVec2(f.a.x, y), axis);
    const std::string l = tick_label(v, yt);
    dl->AddText(ImVec2(f.a.x - 6 - ImGui::CalcTextSize(l.c_str()).x, y - 0.5f * lh), text, l.c_str());
  }
  for (double v : xt.values) {
    const float x = f.at(v, f.y_lo).x;
    dl->AddLine(ImVec2(x, f.b.y), ImVec2(x, f.b.y + 4), axis);
    const std::string l = tick_label(v, xt);
    dl->AddText(ImVec2(x - 0.5f * ImGui::CalcTextSize(l.c_str()).x, f.b.y + 5), text, l.c_str());
  }
  dl->AddLine(f.a, ImVec2(f.a.x, f.b.y), axis);
  dl->AddLine(ImVec2(f.a.x, f.b.y), f.b, axis);
}

// The sample nearest the mouse: a marker and a tooltip with its x and y; returns its index.
int draw_hover(ImDrawList* dl, const PlotFrame& f, const LinePlot& p) {
  const float mx = ImGui::GetIO().MousePos.x;
  const double x = f.x_lo + (f.x_hi - f.x_lo) * (mx - f.a.x) / std::max(1.f, f.b.x - f.a.x);
  const int i = std::clamp(static_cast<int>(std::lround((x - p.x0) / p.dx)), 0, p.count - 1);
  const double xi = p.x0 + i * p.dx;
  const ImVec2 q = f.at(xi, p.y[i]);
  dl->AddLine(ImVec2(q.x, f.a.y), ImVec2(q.x, f.b.y), ImGui::GetColorU32(ImGuiCol_TextDisabled));
  dl->AddCircleFilled(q, 4, ImGui::GetColorU32(ImGuiCol_PlotLinesHovered));
  ImGui::SetTooltip("%s %g: %.5g", p.x_title.c_str(), xi, static_cast<double>(p.y[i]));
  return i;
}

}  // namespace

PlotDrawn draw_line_plot(const LinePlot& p) {
  if (!p.y || p.count < 1) return {};
  const float title_y = ImGui::GetCursorPosY();
  ImGui::TextWrapped("%s", p.y_title.c_str());
  const float lh = ImGui::GetTextLineHeight();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const float w = std::max(160.f, ImGui::GetContentRegionAvail().x);
  const float h = std::max(4 * lh + 40, p.height - (ImGui::GetCursorPosY() - title_y));
  ImGui::InvisibleButton(p.id.c_str(), ImVec2(w, h));
  const bool hovered = ImGui::IsItemHovered();
  const auto [mn, mx] = std::minmax_element(p.y, p.y + p.count);
  const AxisTicks yt = nice_ticks(*mn, *mx, 5, true);
  float label_w = 0;
  for (double v : yt.values) label_w = std::max(label_w, ImGui::CalcTextSize(tick_label(v, yt).c_str()).x);
  PlotFrame f{ImVec2(o.x + label_w + 10, o.y + 0.5f * lh), ImVec2(o.x + w - 0.5f * lh - 4, o.y + h - 2 * lh - 10),
              p.x0, p.x0 + (p.count - 1) * p.dx, yt.lo, yt.hi};
  if (p.count == 1) f.x_lo -= 0.5 * p.dx, f.x_hi += 0.5 * p.dx;
  const int max_x_ticks = std::clamp(static_cast<int>((f.b.x - f.a.x) / (3 * lh + 6)), 2, 11);
  const AxisTicks xt = nice_ticks(f.x_lo, f.x_hi, max_x_ticks, false, p.dx);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  draw_axes(dl, f, xt, yt);
  std::vector<ImVec2> pts;
  for (int i = 0; i < p.count; ++i) pts.push_back(f.at(p.x0 + i * p.dx, p.y[i]));
  const ImU32 line = ImGui::GetColorU32(ImGuiCol_PlotLines);
  dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), line, 0, 1.5f);
  if (p.count <= 60)
    for (const ImVec2& q : pts) dl->AddCircleFilled(q, 2.5f, line);
  const ImVec2 ts = ImGui::CalcTextSize(p.x_title.c_str());
  dl->AddText(ImVec2(0.5f * (f.a.x + f.b.x - ts.x), f.b.y + lh + 7), ImGui::GetColorU32(ImGuiCol_TextDisabled), p.x_title.c_str());
  PlotDrawn out{xt, yt, f.a, f.b, f.x_lo, f.x_hi, -1};
  if (hovered) out.hovered = draw_hover(dl, f, p);
  return out;
}

ImVec2 colour_bar_size(const ColourBar& bar) {
  const AxisTicks t = nice_ticks(bar.lo, bar.hi, 6, false);
  float label_w = 0;
  for (double v : t.values) {
    char l[64];
    std::snprintf(l, sizeof l, ">= %s %s", tick_label(v, t).c_str(), bar.unit.c_str());
    label_w = std::max(label_w, ImGui::CalcTextSize(l).x);
  }
  const ImVec2 title = ImGui::CalcTextSize(bar.title.c_str());
  return ImVec2(std::max(title.x, 18 + label_w) + 12, title.y + 150);
}

void draw_colour_bar(ImDrawList* dl, ImVec2 p0, ImVec2 size, const ColourBar& bar) {
  const float lh = ImGui::GetTextLineHeight();
  const ImVec2 title = ImGui::CalcTextSize(bar.title.c_str());
  dl->AddRectFilled(p0, ImVec2(p0.x + size.x, p0.y + size.y), IM_COL32(20, 20, 24, 200), 4);
  dl->AddText(ImVec2(p0.x + 6, p0.y + 4), IM_COL32(230, 230, 230, 255), bar.title.c_str());
  const float x0 = p0.x + 8, x1 = x0 + 14, top = p0.y + title.y + 6 + 0.5f * lh, bottom = p0.y + size.y - 6 - 0.5f * lh;
  constexpr int kBands = 16;  // the ramp is piecewise linear over 4 pieces: 16 bands draw it exactly
  for (int i = 0; i < kBands; ++i) {
    const float f0 = static_cast<float>(i) / kBands, f1 = static_cast<float>(i + 1) / kBands;
    const float y0 = bottom - f0 * (bottom - top), y1 = bottom - f1 * (bottom - top);
    const ImU32 c0 = rgb(colour_ramp(f0)), c1 = rgb(colour_ramp(f1));
    dl->AddRectFilledMultiColor(ImVec2(x0, y1), ImVec2(x1, y0), c1, c1, c0, c0);
  }
  dl->AddRect(ImVec2(x0, top), ImVec2(x1, bottom), IM_COL32(200, 200, 200, 255));
  const AxisTicks t = nice_ticks(bar.lo, bar.hi, 6, false);
  for (double v : t.values) {
    const float y = bottom - static_cast<float>((v - bar.lo) / (bar.hi - bar.lo)) * (bottom - top);
    dl->AddLine(ImVec2(x1, y), ImVec2(x1 + 4, y), IM_COL32(200, 200, 200, 255));
    const bool open = bar.hi_open && std::abs(v - bar.hi) < 1e-6 * t.step;
    char l[64];
    std::snprintf(l, sizeof l, "%s%s %s", open ? ">= " : "", tick_label(v, t).c_str(), bar.unit.c_str());
    dl->AddText(ImVec2(x1 + 7, y - 0.5f * lh), IM_COL32(230, 230, 230, 255), l);
  }
}

}  // namespace tt::ui
