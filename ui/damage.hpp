#pragma once
// Partial redraw (issue 24, item 3): a software rasteriser (llvmpipe) spends most of a studio
// frame filling the whole window, while a frame woken by a job's progress changes a progress bar
// and a line of text. The studio draws into a framebuffer that keeps the last frame; each frame
// redraws only the rectangle where ImGui's draw lists changed since the last one. A draw list is
// compared by a hash of its vertices, indices and commands; a texture whose pixels change under
// the same id (a camera view re-rendered, an image uploaded) is announced by
// mark_texture_changed(id), and the frame redraws where that texture is drawn.
#include <cstdint>
#include <vector>

struct ImDrawData;

namespace tt::ui {

/// The GL texture `id` changed its pixels: the next frame redraws where ImGui draws it.
void mark_texture_changed(unsigned id);
/// Some texture changed in a way not tied to one id: the next frame redraws everything.
void mark_textures_changed();

/// A pixel rectangle of the framebuffer, in ImGui's display coordinates; empty when x1 <= x0.
struct DamageRect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};

class DamageTracker {
 public:
  /// The rectangle this frame must redraw: the union of the old and new bounds of every draw
  /// list that changed; the whole display on the first frame, after a resize, a change in the
  /// number of draw lists, mark_textures_changed() or a draw callback; empty when nothing
  /// changed. A texture marked changed adds the rectangles where this frame draws it.
  DamageRect update(const ImDrawData& d);
  /// Restricts every draw command of `d` to `r` (the OpenGL backend skips commands whose clip
  /// rectangle ends up empty), so rendering `d` touches only `r`.
  static void clip(ImDrawData& d, const DamageRect& r);
  /// Forget the last frame (its pixels are gone): the next update redraws everything.
  void invalidate() { lists_.clear(); }
  /// Share of the display redrawn by the last update (0..1), for the studio's profile.
  double last_share() const { return last_share_; }

 private:
  struct ListSig {
    uint64_t hash = 0;
    DamageRect bounds;
  };
  std::vector<ListSig> lists_;
  float w_ = -1, h_ = -1;
  uint64_t textures_ = 0;  // the texture change counter at the last update
  double last_share_ = 1;
};

}  // namespace tt::ui
