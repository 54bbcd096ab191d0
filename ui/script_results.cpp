// The script driver's commands for the Results plots (ui/script.hpp).
#include <iomanip>
#include <ostream>

#include "ui/script.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

namespace {

void print_ticks(std::ostream& out, const char* what, const AxisTicks& t) {
  out << " " << what;
  for (double v : t.values) out << " " << tick_label(v, t);
  out << ";";
}

}  // namespace

// -1 when `c` is none of these, else 1 to draw a frame and 0 when the script failed.
int ScriptRunner::step_results(const ScriptCommand& c) {
  const std::string& n = c.name;
  if (n == "plot") {
    if (!studio_.set_plot(c.args[0])) return fail("plot: expected energy, E_sil or Jaccard"), 0;
    next();
    return 1;
  }
  if (n == "hover_plot" || n == "print_plot") {
    const auto& shown = studio_.shown_plot();
    if (!shown) return phase_++ < 3 ? 1 : (fail("no plot is shown"), 0);
    if (n == "hover_plot") {
      // The mouse over the data x given, halfway up the plot; two frames for the tooltip.
      host_.input().mouse_x = shown->drawn.screen_x(std::stod(c.args[0]));
      host_.input().mouse_y = 0.5f * (shown->drawn.a.y + shown->drawn.b.y);
      if (phase_++ < 2) return 1;
      next();
      return 1;
    }
    out_ << "plot " << shown->name << ": " << shown->values.size() << " values;";
    print_ticks(out_, "y ticks", shown->drawn.y);
    print_ticks(out_, "x ticks", shown->drawn.x);
    const int h = shown->drawn.hovered;
    if (h >= 0)
      out_ << std::defaultfloat << std::setprecision(6) << " hovered x " << shown->x0 + h * shown->dx << " value "
           << shown->values[static_cast<size_t>(h)];
    out_ << std::endl;
    next();
    return 1;
  }
  return -1;
}

}  // namespace tt::ui
