// The script driver's commands for File > New capture (ui/script.hpp).
#include <iomanip>
#include <ostream>

#include "ui/script.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

namespace {

int page_of(const std::string& name) {
  for (int p = 0; p < 4; ++p)
    if (name == std::vector<std::string>{"streams", "calibration", "frames", "write"}[static_cast<size_t>(p)]) return p;
  return -1;
}

/// What a finished step found, one line per result.
void print_results(const NewCaptureDraft& d, std::ostream& out) {
  for (const auto& c : d.cameras) {
    if (c.stream_frames > 0)
      out << "stream " << c.name << ": " << c.stream_frames << " frames, " << c.stream_size.width << "x" << c.stream_size.height << "\n";
    if (c.calibrated)
      out << "intrinsics " << c.name << ": rms " << std::fixed << std::setprecision(3) << c.calibrated->camera.rms << " px\n";
    if (c.stereo_calibrated)
      out << "stereo " << c.name << ": rms " << std::fixed << std::setprecision(3) << c.stereo_calibrated->rms << " px, baseline "
          << std::setprecision(6) << c.stereo_calibrated->baseline_m << " m\n";
  }
  if (d.turntable()) out << "turntable: " << d.turntable()->frames.size() << " frames, step " << d.turntable()->step_deg << " deg\n";
  if (d.rig()) out << "rig: " << d.rig()->cameras.size() << " cameras, " << d.rig()->frames.size() << " table poses\n";
  for (const auto& line : d.table_notes()) out << "table: " << line << "\n";
  for (size_t i = 0; i < d.previews().size(); ++i)
    out << "preview " << d.cameras[i].name << ": " << std::setprecision(3) << d.previews()[i].coverage << " subject ("
        << d.previews()[i].source << d.previews()[i].error << ")\n";
  out << std::flush;
}

}  // namespace

// -1 when `c` is none of these, else 1 to draw a frame and 0 when the script failed.
int ScriptRunner::step_new_capture(const ScriptCommand& c) {
  const std::string& n = c.name;
  NewCaptureWizard& w = studio_.new_capture();
  if (n == "new_capture") {
    w.open();
    next();
    return 1;
  }
  if (n == "new_capture_set") {
    std::string err;
    if (w.busy() || !w.draft().set(c.args[0], c.args[1], &err)) return fail(w.busy() ? "a step is running" : err), 0;
    next();
    return 1;
  }
  if (n == "new_capture_page") {
    if (page_of(c.args[0]) < 0) return fail("unknown page '" + c.args[0] + "'"), 0;
    w.set_page(page_of(c.args[0]));
    next();
    return 1;
  }
  if (n == "new_capture_run") {
    std::string err;
    if (!w.run(c.args[0], c.args.size() > 1 ? std::stoi(c.args[1]) : 0, &err)) return fail(err), 0;
    next();
    return 1;
  }
  if (n != "new_capture_wait") return -1;
  const double elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - phase_start_).count();
  if (w.busy()) {
    if (!c.args.empty() && elapsed_ms > std::stod(c.args[0])) return fail("the step still runs after " + c.args[0] + " ms"), 0;
    return 1;
  }
  if (phase_++ < 2) return 1;  // frames for the wizard to take in the results (and a write to open)
  const JobStatus st = w.status();
  if (st.state != JobState::kDone) return fail(st.name + " " + job_state_name(st.state) + ": " + st.error), 0;
  out_ << st.name << " done\n";
  print_results(w.draft(), out_);
  next();
  return 1;
}

}  // namespace tt::ui
