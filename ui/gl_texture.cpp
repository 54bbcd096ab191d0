#include "ui/gl_texture.hpp"
#include "ui/damage.hpp"

#include <stdexcept>
#include <utility>

#include <glad/gl.h>

namespace tt::ui {

GlTexture::GlTexture(const cv::Mat& image) { upload(image); }

GlTexture::~GlTexture() {
  if (id_) glDeleteTextures(1, &id_);
}

GlTexture::GlTexture(GlTexture&& o) noexcept
    : id_(std::exchange(o.id_, 0)), w_(o.w_), h_(o.h_), channels_(o.channels_) {}

GlTexture& GlTexture::operator=(GlTexture&& o) noexcept {
  if (this != &o) {
    if (id_) glDeleteTextures(1, &id_);
    id_ = std::exchange(o.id_, 0);
    w_ = o.w_;
    h_ = o.h_;
    channels_ = o.channels_;
  }
  return *this;
}

void GlTexture::upload(const cv::Mat& image) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw std::invalid_argument("GlTexture: expected an 8-bit image with 1, 3 or 4 channels");
  const cv::Mat img = image.isContinuous() ? image : image.clone();
  const bool fresh = !id_;
  if (fresh) glGenTextures(1, &id_);
  glBindTexture(GL_TEXTURE_2D, id_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  const GLenum fmt = img.channels() == 1 ? GL_RED : img.channels() == 3 ? GL_BGR : GL_BGRA;
  const GLint internal = img.channels() == 1 ? GL_R8 : img.channels() == 3 ? GL_RGB8 : GL_RGBA8;
  const GLenum type = img.channels() == 4 ? GL_UNSIGNED_INT_8_8_8_8_REV : GL_UNSIGNED_BYTE;
  // New pixels of the same size replace the old ones in place (a software GL re-allocates and
  // synchronises on a new image specification).
  if (!fresh && img.cols == w_ && img.rows == h_ && img.channels() == channels_)
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, img.cols, img.rows, fmt, type, img.data);
  else
    glTexImage2D(GL_TEXTURE_2D, 0, internal, img.cols, img.rows, 0, fmt, type, img.data);
  mark_texture_changed(id_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  if (img.channels() == 1) {
    const GLint swz[4] = {GL_RED, GL_RED, GL_RED, GL_ONE};
    glTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_RGBA, swz);
  }
  w_ = img.cols;
  h_ = img.rows;
  channels_ = img.channels();
}

}  // namespace tt::ui
