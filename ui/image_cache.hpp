#pragma once
// Decoded capture images and masks for the image views (issue 9, item 3: scrubbing is
// immediate). A background thread decodes files (newest request first, so the frame being
// looked at comes before prefetches); the UI thread uploads them as GL textures, a few per frame,
// and evicts the least recently used beyond the capacity.
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>

#include <opencv2/core.hpp>

#include "core/capture/capture.hpp"
#include "ui/gl_texture.hpp"

namespace tt::ui {

enum class ImageKind { kImage = 0, kMask = 1 };

class ImageCache {
 public:
  struct Entry {
    GlTexture texture;
    cv::Mat pixels;      // kept for masks (silhouette comparison); empty for colour images
    std::string error;   // decoding failed (shown in the view; not retried)
    unsigned long last_used = 0;
  };

  explicit ImageCache(size_t capacity = 160);
  ~ImageCache();
  ImageCache(const ImageCache&) = delete;
  ImageCache& operator=(const ImageCache&) = delete;

  /// Drops everything and serves a new capture (nullptr: none).
  void set_capture(std::shared_ptr<const capture::Capture> cap);

  /// The resident entry, or nullptr after queueing an urgent load.
  const Entry* get(int camera, int frame, ImageKind kind);
  /// Queues a load behind the urgent ones (no-op when resident or queued).
  void prefetch(int camera, int frame, ImageKind kind);
  /// Drops one resident entry (its file changed); the next get() reads it again.
  void forget(int camera, int frame, ImageKind kind);
  /// UI thread, once per frame: uploads up to `max_uploads` decoded images, evicts beyond capacity.
  void pump(int max_uploads = 4);
  /// True when nothing is queued or decoding and nothing waits for upload.
  bool idle() const;
  size_t resident() const { return entries_.size(); }

 private:
  using Key = std::tuple<int, int, int>;  // camera, frame, kind
  struct Decoded {
    Key key;
    cv::Mat pixels;
    std::string error;
    unsigned long generation;
  };
  void run(std::stop_token st);

  size_t capacity_;
  std::map<Key, Entry> entries_;
  unsigned long tick_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable_any cv_;
  std::shared_ptr<const capture::Capture> cap_;
  unsigned long generation_ = 0;
  std::deque<Key> queue_;        // front is served first
  std::map<Key, bool> queued_;   // queued or decoding
  std::deque<Decoded> decoded_;
  int busy_ = 0;
  std::jthread worker_;
};

}  // namespace tt::ui
