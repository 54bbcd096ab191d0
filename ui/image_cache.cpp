#include "ui/image_cache.hpp"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace tt::ui {

ImageCache::ImageCache(size_t capacity) : capacity_(capacity) {
  worker_ = std::jthread([this](std::stop_token st) { run(st); });
}

ImageCache::~ImageCache() {
  worker_.request_stop();
  cv_.notify_all();
}

void ImageCache::set_capture(std::shared_ptr<const capture::Capture> cap) {
  std::lock_guard<std::mutex> g(mutex_);
  cap_ = std::move(cap);
  ++generation_;
  queue_.clear();
  queued_.clear();
  decoded_.clear();
  entries_.clear();
}

const ImageCache::Entry* ImageCache::get(int camera, int frame, ImageKind kind) {
  const Key key{camera, frame, static_cast<int>(kind)};
  auto it = entries_.find(key);
  if (it != entries_.end()) {
    it->second.last_used = ++tick_;
    return &it->second;
  }
  std::lock_guard<std::mutex> g(mutex_);
  if (!cap_) return nullptr;
  if (queued_.count(key)) {
    // Move it to the front: the operator is looking at it now.
    auto q = std::find(queue_.begin(), queue_.end(), key);
    if (q != queue_.end()) {
      queue_.erase(q);
      queue_.push_front(key);
    }
  } else {
    queued_[key] = true;
    queue_.push_front(key);
    cv_.notify_one();
  }
  return nullptr;
}

void ImageCache::forget(int camera, int frame, ImageKind kind) {
  entries_.erase(Key{camera, frame, static_cast<int>(kind)});
}

void ImageCache::prefetch(int camera, int frame, ImageKind kind) {
  const Key key{camera, frame, static_cast<int>(kind)};
  if (entries_.count(key)) return;
  std::lock_guard<std::mutex> g(mutex_);
  if (!cap_ || queued_.count(key)) return;
  queued_[key] = true;
  queue_.push_back(key);
  cv_.notify_one();
}

void ImageCache::run(std::stop_token st) {
  for (;;) {
    Key key;
    std::shared_ptr<const capture::Capture> cap;
    unsigned long gen;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, st, [this] { return !queue_.empty(); });
      if (st.stop_requested()) return;
      key = queue_.front();
      queue_.pop_front();
      cap = cap_;
      gen = generation_;
      ++busy_;
    }
    Decoded d{key, {}, {}, gen};
    try {
      const auto [c, t, kind] = key;
      if (kind == static_cast<int>(ImageKind::kMask)) {
        d.pixels = cap->load_mask(c, t);
      } else {
        // BGRA is the software rasteriser's own layout: the upload on the UI thread is a copy.
        cv::cvtColor(cap->load_image(c, t), d.pixels, cv::COLOR_BGR2BGRA);
      }
    } catch (const std::exception& e) {
      d.error = e.what();
    }
    std::lock_guard<std::mutex> g(mutex_);
    --busy_;
    if (gen == generation_) decoded_.push_back(std::move(d));
  }
}

void ImageCache::pump(int max_uploads) {
  std::vector<Decoded> batch;
  {
    std::lock_guard<std::mutex> g(mutex_);
    while (!decoded_.empty() && static_cast<int>(batch.size()) < max_uploads) {
      batch.push_back(std::move(decoded_.front()));
      decoded_.pop_front();
      queued_.erase(batch.back().key);
    }
  }
  for (auto& d : batch) {
    Entry e;
    e.error = d.error;
    if (d.error.empty()) {
      e.texture.upload(d.pixels);
      if (std::get<2>(d.key) == static_cast<int>(ImageKind::kMask)) e.pixels = std::move(d.pixels);
    }
    e.last_used = ++tick_;
    entries_[d.key] = std::move(e);
  }
  while (entries_.size() > capacity_) {
    auto oldest = std::min_element(entries_.begin(), entries_.end(),
                                   [](const auto& a, const auto& b) { return a.second.last_used < b.second.last_used; });
    entries_.erase(oldest);
  }
}

bool ImageCache::idle() const {
  std::lock_guard<std::mutex> g(mutex_);
  return queue_.empty() && busy_ == 0 && decoded_.empty();
}

}  // namespace tt::ui
