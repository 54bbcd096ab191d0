#include "ui/damage.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <mutex>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include <imgui.h>

namespace tt::ui {

namespace {

// Every texture change gets the next number of one counter; a tracker takes the changes
// numbered after its last update. Id 0 stands for "every texture".
std::mutex g_mu;
uint64_t g_change_count = 0;
std::unordered_map<unsigned, uint64_t> g_last_change;  // texture id -> number of its last change

void note_change(unsigned id) {
  std::lock_guard<std::mutex> lock(g_mu);
  g_last_change[id] = ++g_change_count;
}

// The textures changed after change number `since` (0 in the set: all of them) and the counter now.
std::unordered_set<unsigned> changes_after(uint64_t since, uint64_t& now) {
  std::lock_guard<std::mutex> lock(g_mu);
  std::unordered_set<unsigned> ids;
  for (const auto& [id, n] : g_last_change)
    if (n > since) ids.insert(id);
  now = g_change_count;
  return ids;
}

unsigned texture_of(const ImDrawCmd& c) { return static_cast<unsigned>(reinterpret_cast<uintptr_t>(c.TextureId)); }

DamageRect unite(const DamageRect& a, const DamageRect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

DamageRect intersect(const DamageRect& a, const DamageRect& b) {
  return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
}

template <class T>
uint64_t hash_bytes(const ImVector<T>& v, uint64_t seed) {
  const std::string_view bytes(reinterpret_cast<const char*>(v.Data), sizeof(T) * static_cast<size_t>(v.Size));
  return seed * 1099511628211ull ^ std::hash<std::string_view>{}(bytes);
}

// A rectangle grown to whole pixels and one more for rounding.
DamageRect grown(const DamageRect& b) {
  if (b.empty()) return {};
  return {std::floor(b.x0) - 1, std::floor(b.y0) - 1, std::ceil(b.x1) + 1, std::ceil(b.y1) + 1};
}

// What a draw list paints: its vertices' bounds within its commands' clip rectangles, grown to
// whole pixels and one more for rounding.
DamageRect bounds_of(const ImDrawList& l) {
  DamageRect clip, verts;
  for (const ImDrawCmd& c : l.CmdBuffer)
    if (c.ElemCount > 0) clip = unite(clip, {c.ClipRect.x, c.ClipRect.y, c.ClipRect.z, c.ClipRect.w});
  if (l.VtxBuffer.Size == 0 || clip.empty()) return {};
  verts = {l.VtxBuffer[0].pos.x, l.VtxBuffer[0].pos.y, l.VtxBuffer[0].pos.x, l.VtxBuffer[0].pos.y};
  for (const ImDrawVert& v : l.VtxBuffer) {
    verts.x0 = std::min(verts.x0, v.pos.x), verts.y0 = std::min(verts.y0, v.pos.y);
    verts.x1 = std::max(verts.x1, v.pos.x), verts.y1 = std::max(verts.y1, v.pos.y);
  }
  return grown(intersect(clip, verts));
}

// What one command paints: its triangles' bounds within its clip rectangle.
DamageRect bounds_of(const ImDrawList& l, const ImDrawCmd& c) {
  if (c.ElemCount == 0) return {};
  DamageRect verts{1e30f, 1e30f, -1e30f, -1e30f};
  for (unsigned e = c.IdxOffset; e < c.IdxOffset + c.ElemCount; ++e) {
    const ImVec2 p = l.VtxBuffer[static_cast<int>(c.VtxOffset + l.IdxBuffer[static_cast<int>(e)])].pos;
    verts.x0 = std::min(verts.x0, p.x), verts.y0 = std::min(verts.y0, p.y);
    verts.x1 = std::max(verts.x1, p.x), verts.y1 = std::max(verts.y1, p.y);
  }
  return grown(intersect({c.ClipRect.x, c.ClipRect.y, c.ClipRect.z, c.ClipRect.w}, verts));
}

}  // namespace

void mark_texture_changed(unsigned id) {
  if (id != 0) note_change(id);
}
void mark_textures_changed() { note_change(0); }

DamageRect DamageTracker::update(const ImDrawData& d) {
  const DamageRect all{0, 0, d.DisplaySize.x, d.DisplaySize.y};
  std::vector<ListSig> now;
  now.reserve(static_cast<size_t>(d.CmdListsCount));
  bool callback = false;
  for (int i = 0; i < d.CmdListsCount; ++i) {
    const ImDrawList& l = *d.CmdLists[i];
    const uint64_t h = hash_bytes(l.CmdBuffer, hash_bytes(l.IdxBuffer, hash_bytes(l.VtxBuffer, 1469598103934665603ull)));
    for (const ImDrawCmd& c : l.CmdBuffer) callback = callback || c.UserCallback != nullptr;
    now.push_back({h, bounds_of(l)});
  }
  // Partial redraw assumes ImGui's coordinates are the framebuffer's pixels.
  const bool unit = d.DisplayPos.x == 0 && d.DisplayPos.y == 0 && d.FramebufferScale.x == 1 && d.FramebufferScale.y == 1;
  const std::unordered_set<unsigned> changed = changes_after(textures_, textures_);
  const bool full = !unit || callback || lists_.size() != now.size() || d.DisplaySize.x != w_ || d.DisplaySize.y != h_ ||
                    changed.count(0) > 0;
  DamageRect r;
  if (full) {
    r = all;
  } else {
    for (size_t i = 0; i < now.size(); ++i)
      if (now[i].hash != lists_[i].hash) r = unite(r, unite(now[i].bounds, lists_[i].bounds));
    if (!changed.empty())
      for (int i = 0; i < d.CmdListsCount; ++i)
        for (const ImDrawCmd& c : d.CmdLists[i]->CmdBuffer)
          if (changed.count(texture_of(c))) r = unite(r, bounds_of(*d.CmdLists[i], c));
    r = intersect(r, all);
  }
  lists_ = std::move(now);
  w_ = d.DisplaySize.x, h_ = d.DisplaySize.y;
  const double area = static_cast<double>(all.x1) * all.y1;
  last_share_ = r.empty() || area <= 0 ? 0.0 : (static_cast<double>(r.x1) - r.x0) * (r.y1 - r.y0) / area;
  return r.empty() ? DamageRect{} : r;
}

void DamageTracker::clip(ImDrawData& d, const DamageRect& r) {
  for (int i = 0; i < d.CmdListsCount; ++i)
    for (ImDrawCmd& c : d.CmdLists[i]->CmdBuffer) {
      // The backend's scissor (GL rows from the bottom) truncates the left edge, the bottom
      // edge and the size: intersect that pixel rectangle, so that the clipped command covers
      // exactly the pixels of r that the whole one would.
      const float H = d.DisplaySize.y, x0 = std::trunc(c.ClipRect.x), bottom = std::trunc(H - c.ClipRect.w);
      const DamageRect px{x0, H - bottom - std::trunc(c.ClipRect.w - c.ClipRect.y), x0 + std::trunc(c.ClipRect.z - c.ClipRect.x),
                          H - bottom};
      const DamageRect k = intersect(px, r);
      c.ClipRect = k.empty() ? ImVec4(0, 0, 0, 0) : ImVec4(k.x0, k.y0, k.x1, k.y1);
    }
}

}  // namespace tt::ui
