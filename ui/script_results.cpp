// The script driver's commands for the Results plots, the job's progress and the idle studio
// (ui/script.hpp).
#include <sys/resource.h>

#include <cmath>
#include <iomanip>
#include <ostream>

#include "ui/script.hpp"
#include "ui/studio.hpp"
#include "ui/time_left.hpp"

namespace tt::ui {

namespace {

// CPU seconds (user + system) of the whole process, every thread included.
double process_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(ru.ru_utime) + s(ru.ru_stime);
}

void print_ticks(std::ostream& out, const char* what, const AxisTicks& t) {
  out << " " << what;
  for (double v : t.values) out << " " << tick_label(v, t);
  out << ";";
}

}  // namespace

// -1 when `c` is none of these, else 1 to draw a frame and 0 when the script failed.
int ScriptRunner::step_results(const ScriptCommand& c) {
  const std::string& n = c.name;
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - phase_start_).count();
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
  if (n == "idle") {
    // Nothing to do for SECONDS: the studio waits for events as a window does (the host sleeps
    // in its idle wait); prints the process's CPU time over that wall time.
    if (phase_ == 0) {
      idle_cpu0_ = process_cpu_s();
      idle_frames0_ = studio_.frame_times().size();
      phase_ = 1;
      phase_start_ = Clock::now();
      return 1;
    }
    if (elapsed_s < std::stod(c.args[0])) return 1;
    const double cpu = process_cpu_s() - idle_cpu0_;
    out_ << std::fixed << std::setprecision(3) << "idle " << elapsed_s << " s: CPU " << cpu << " s, "
         << 100 * cpu / elapsed_s << "% of a core, " << studio_.frame_times().size() - idle_frames0_ << " frames"
         << std::endl;
    next();
    return 1;
  }
  if (n == "print_job") {
    const JobStatus st = studio_.jobs().status();
    out_ << std::fixed << std::setprecision(3) << "job " << (st.name.empty() ? "none" : st.name) << " "
         << job_state_name(st.state) << " after " << st.elapsed_s << " s: " << std::setprecision(1) << 100 * st.fraction
         << "% of the job, phase " << (st.phase.empty() ? "-" : st.phase) << ", "
         << (st.remaining_s ? time_left_text(*st.remaining_s) : "no time left shown");
    if (st.remaining_s) out_ << " (" << *st.remaining_s << " s)";
    out_ << std::endl;
    next();
    return 1;
  }
  return -1;
}

}  // namespace tt::ui
