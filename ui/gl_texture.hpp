#pragma once
// A 2D GL texture made from an OpenCV image (BGR 8-bit or single-channel 8-bit masks, shown
// grey). Owned by the UI thread; needs a current context.
#include <opencv2/core.hpp>

namespace tt::ui {

class GlTexture {
 public:
  GlTexture() = default;
  explicit GlTexture(const cv::Mat& image);
  ~GlTexture();
  GlTexture(GlTexture&& o) noexcept;
  GlTexture& operator=(GlTexture&& o) noexcept;
  GlTexture(const GlTexture&) = delete;
  GlTexture& operator=(const GlTexture&) = delete;

  void upload(const cv::Mat& image);
  unsigned id() const { return id_; }
  int width() const { return w_; }
  int height() const { return h_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  unsigned id_ = 0;
  int w_ = 0, h_ = 0, channels_ = 0;
};

}  // namespace tt::ui
