#include "core/texture/texture_bake.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/texture/atlas_raster.hpp"
#include "core/render/depth_raster.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::texture {

namespace {

struct Sample {
  float w = 0;
  std::uint8_t c[3] = {0, 0, 0};  // B, G, R
};

inline void bilinear(const cv::Mat& img, double u, double v, float out[3]) {
  const int x0 = std::clamp(static_cast<int>(std::floor(u)), 0, img.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(v)), 0, img.rows - 1);
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const float fx = static_cast<float>(std::clamp(u - x0, 0.0, 1.0)), fy = static_cast<float>(std::clamp(v - y0, 0.0, 1.0));
  const auto& a = img.at<cv::Vec3b>(y0, x0);
  const auto& b = img.at<cv::Vec3b>(y0, x1);
  const auto& c = img.at<cv::Vec3b>(y1, x0);
  const auto& d = img.at<cv::Vec3b>(y1, x1);
  for (int k = 0; k < 3; ++k)
    out[k] = (1 - fy) * ((1 - fx) * a[k] + fx * b[k]) + fy * ((1 - fx) * c[k] + fx * d[k]);
}

void check_inputs(const body::SkinnedModel& model, const UvAtlas& atlas, const std::vector<Eigen::VectorXd>& poses) {
  if (model.rest.empty() || model.rest.triangles.empty()) input_error("texture bake: the model's rest mesh is empty");
  if (atlas.triangles.size() != model.rest.triangles.size())
    input_error("texture bake: the atlas has " + std::to_string(atlas.triangles.size()) + " triangles, the model " +
                std::to_string(model.rest.triangles.size()));
  if (model.weights.size() != model.rest.vertices.size())
    input_error("texture bake: skin weights for " + std::to_string(model.weights.size()) + " vertices, mesh has " +
                std::to_string(model.rest.vertices.size()));
  const int nd = model.skeleton.dof_count();
  for (size_t t = 0; t < poses.size(); ++t)
    if (poses[t].size() != nd)
      input_error("texture bake: pose of frame " + std::to_string(t) + " has " + std::to_string(poses[t].size()) +
                  " values, the skeleton " + std::to_string(nd));
}

}  // namespace

void push_pull_fill(cv::Mat& colour, const cv::Mat& weight) {
  CV_Assert(colour.type() == CV_32FC3 && weight.type() == CV_32FC1 && colour.size() == weight.size());
  std::vector<cv::Mat> C{colour.clone()}, W;
  cv::Mat w0;
  cv::threshold(weight, w0, 0.0, 1.0, cv::THRESH_BINARY);
  W.push_back(w0);
  // Pull: each coarser level is the weighted average of its 2x2 children, weights capped at 1.
  while (C.back().cols > 1 || C.back().rows > 1) {
    const cv::Mat &c = C.back(), &w = W.back();
    const int nw = (c.cols + 1) / 2, nh = (c.rows + 1) / 2;
    cv::Mat cc(nh, nw, CV_32FC3, cv::Scalar::all(0)), ww(nh, nw, CV_32F, cv::Scalar(0));
    for (int y = 0; y < c.rows; ++y)
      for (int x = 0; x < c.cols; ++x) {
        const float wi = w.at<float>(y, x);
        if (wi <= 0) continue;
        cc.at<cv::Vec3f>(y / 2, x / 2) += wi * c.at<cv::Vec3f>(y, x);
        ww.at<float>(y / 2, x / 2) += wi;
      }
    for (int y = 0; y < nh; ++y)
      for (int x = 0; x < nw; ++x) {
        float& wi = ww.at<float>(y, x);
        if (wi > 0) cc.at<cv::Vec3f>(y, x) /= wi;
        wi = std::min(wi, 1.f);
      }
    C.push_back(cc);
    W.push_back(ww);
  }
  // Push: from coarse to fine, texels with weight below 1 blend in the upsampled coarser level.
  for (int k = static_cast<int>(C.size()) - 2; k >= 0; --k) {
    cv::Mat up;
    cv::resize(C[k + 1], up, C[k].size(), 0, 0, cv::INTER_LINEAR);
    for (int y = 0; y < C[k].rows; ++y)
      for (int x = 0; x < C[k].cols; ++x) {
        const float wi = W[k].at<float>(y, x);
        if (wi < 1.f) C[k].at<cv::Vec3f>(y, x) = wi * C[k].at<cv::Vec3f>(y, x) + (1.f - wi) * up.at<cv::Vec3f>(y, x);
      }
  }
  // Keep the given colours exactly where they were known.
  for (int y = 0; y < colour.rows; ++y)
    for (int x = 0; x < colour.cols; ++x)
      if (weight.at<float>(y, x) <= 0) colour.at<cv::Vec3f>(y, x) = C[0].at<cv::Vec3f>(y, x);
}

BakeResult bake_texture(const body::SkinnedModel& model, const UvAtlas& atlas, const std::vector<Eigen::VectorXd>& poses,
                        int view_count, const std::function<BakeView(int)>& get_view, const BakeOptions& opt,
                        const JobContext* job) {
  check_inputs(model, atlas, poses);
  const int K = std::clamp(opt.max_samples, 1, 16);
  const AtlasRaster raster = rasterize_atlas(atlas, opt.border_px);
  const size_t n = raster.count();
  std::vector<Sample> samples(n * K);
  std::vector<std::uint8_t> count(n, 0);
  const auto& tris = model.rest.triangles;

  BakeResult res;
  for (int vi = 0; vi < view_count; ++vi) {
    if (job) {
      job->check_stop();
      job->report(static_cast<double>(vi) / std::max(1, view_count), "texture",
                  "view " + std::to_string(vi + 1) + "/" + std::to_string(view_count));
    }
    const BakeView view = get_view(vi);
    if (!view.camera) input_error("texture bake: view " + std::to_string(vi) + " has no camera");
    const capture::Camera& cam = *view.camera;
    if (view.pose < 0 || view.pose >= static_cast<int>(poses.size()))
      input_error("texture bake: view " + std::to_string(vi) + " (camera " + cam.name + ") refers to frame " +
                  std::to_string(view.pose) + " but " + std::to_string(poses.size()) + " poses were given");
    if (view.image.empty() || view.image.type() != CV_8UC3 || view.image.cols != cam.width || view.image.rows != cam.height)
      input_error("texture bake: image of camera " + cam.name + " frame " + std::to_string(view.pose) +
                  " is not a " + std::to_string(cam.width) + "x" + std::to_string(cam.height) + " colour image");
    const bool use_mask = opt.use_masks && !view.mask.empty();
    if (use_mask && (view.mask.type() != CV_8UC1 || view.mask.size() != view.image.size()))
      input_error("texture bake: mask of camera " + cam.name + " frame " + std::to_string(view.pose) + " has the wrong size or type");

    const geometry::Mesh posed = body::pose_mesh(model, poses[view.pose]);  // Eq. 2
    const capture::Projector proj(cam, view.camera_from_table);
    const cv::Mat depth = render::render_depth(posed.vertices, tris, proj);
    const cv::Mat edist = render::edge_distance(depth, opt.edge_jump_m, use_mask ? view.mask : cv::Mat());
    const Eigen::Vector3d C = view.camera_from_table.inverse().block<3, 1>(0, 3);
    ++res.views_used;

    const size_t block = 4096;
    parallel_for(0, (n + block - 1) / block, [&](size_t bi) {
      const size_t e = std::min(n, (bi + 1) * block);
      for (size_t i = bi * block; i < e; ++i) {
        const auto& t = tris[raster.triangle[i]];
        const Eigen::Vector3f& b = raster.bary[i];
        const Eigen::Vector3d X = (b[0] * posed.vertices[t[0]] + b[1] * posed.vertices[t[1]] + b[2] * posed.vertices[t[2]]).cast<double>();
        Eigen::Vector3d N = (b[0] * posed.normals[t[0]] + b[1] * posed.normals[t[1]] + b[2] * posed.normals[t[2]]).cast<double>();
        if (N.norm() < 1e-12) continue;
        N.normalize();
        const Eigen::Vector3d to_cam = C - X;
        const double cosang = N.dot(to_cam) / to_cam.norm();
        if (cosang < opt.min_cos) continue;
        Eigen::Vector2d uv;
        if (!proj.project(X, uv)) continue;
        if (uv.x() < 0 || uv.y() < 0 || uv.x() > cam.width - 1 || uv.y() > cam.height - 1) continue;
        const int px = static_cast<int>(std::lround(uv.x())), py = static_cast<int>(std::lround(uv.y()));
        const float zb = depth.at<float>(py, px);
        const double z = proj.depth(X);
        if (zb <= 0 || z - zb > opt.depth_tolerance_m) continue;  // occluded
        if (use_mask && view.mask.at<uchar>(py, px) < 128) continue;
        const double ramp = std::clamp((edist.at<float>(py, px) - opt.edge_margin_px) / std::max(1e-6, opt.edge_ramp_px), 0.0, 1.0);
        if (ramp <= 0) continue;
        const float w = static_cast<float>(cosang * cosang * ramp / (z * z));
        float col[3];
        bilinear(view.image, uv.x(), uv.y(), col);
        Sample s;
        s.w = w;
        for (int k = 0; k < 3; ++k) s.c[k] = static_cast<std::uint8_t>(std::clamp(std::lround(col[k]), 0L, 255L));
        Sample* slot = &samples[i * K];
        if (count[i] < K) {
          slot[count[i]++] = s;
        } else {
          int m = 0;
          for (int k = 1; k < K; ++k)
            if (slot[k].w < slot[m].w) m = k;
          if (slot[m].w < w) slot[m] = s;
        }
      }
    });
  }

  // Robust blend: weighted median per channel, then the weighted mean of the samples within
  // outlier_threshold of it (all channels).
  const int S = raster.size;
  cv::Mat colour(S, S, CV_32FC3, cv::Scalar::all(0));
  res.weight = cv::Mat(S, S, CV_32F, cv::Scalar(0));
  size_t seen_inside = 0, inside = 0, kept_total = 0, rejected_total = 0;
  for (size_t i = 0; i < n; ++i) {
    inside += raster.inside[i];
    const int m = count[i];
    if (m == 0) continue;
    seen_inside += raster.inside[i];
    const Sample* s = &samples[i * K];
    float med[3];
    for (int k = 0; k < 3; ++k) {
      std::array<std::pair<int, float>, 16> v;
      float tot = 0;
      for (int j = 0; j < m; ++j) v[j] = {s[j].c[k], s[j].w}, tot += s[j].w;
      std::sort(v.begin(), v.begin() + m);
      float acc = 0;
      med[k] = static_cast<float>(v[m - 1].first);
      for (int j = 0; j < m; ++j) {
        acc += v[j].second;
        if (acc >= 0.5f * tot) {
          med[k] = static_cast<float>(v[j].first);
          break;
        }
      }
    }
    cv::Vec3f sum(0, 0, 0);
    float wsum = 0;
    const float thr = static_cast<float>(opt.outlier_threshold * 255.0);
    for (int j = 0; j < m; ++j) {
      const float d = std::max({std::abs(s[j].c[0] - med[0]), std::abs(s[j].c[1] - med[1]), std::abs(s[j].c[2] - med[2])});
      if (d > thr) {
        ++rejected_total;
        continue;
      }
      sum += s[j].w * cv::Vec3f(s[j].c[0], s[j].c[1], s[j].c[2]);
      wsum += s[j].w;
    }
    kept_total += m;
    const int x = raster.texel[i] % S, y = raster.texel[i] / S;
    if (wsum > 0) {
      colour.at<cv::Vec3f>(y, x) = sum / wsum;
      res.weight.at<float>(y, x) = wsum;
    } else {
      colour.at<cv::Vec3f>(y, x) = cv::Vec3f(med[0], med[1], med[2]);
      res.weight.at<float>(y, x) = 1e-6f;
    }
  }
  res.seen_fraction = inside ? static_cast<double>(seen_inside) / inside : 0.0;
  res.rejected_fraction = kept_total ? static_cast<double>(rejected_total) / kept_total : 0.0;
  push_pull_fill(colour, res.weight);
  colour.convertTo(res.texture_bgr, CV_8UC3);
  if (job) job->report(1.0, "texture", "baked from " + std::to_string(res.views_used) + " views");
  return res;
}

BakeResult bake_texture(const body::SkinnedModel& model, const UvAtlas& atlas, const std::vector<Eigen::VectorXd>& poses,
                        const capture::Capture& cap, const BakeOptions& opt, const JobContext* job) {
  if (poses.size() != cap.frames.size())
    input_error("texture bake: " + std::to_string(poses.size()) + " poses for the " + std::to_string(cap.frames.size()) +
                " frames of capture " + cap.root.string());
  struct Key {
    int c, t;
  };
  std::vector<Key> keys;
  const int step = std::max(1, opt.frame_step);
  for (int t = 0; t < static_cast<int>(cap.frames.size()); t += step)
    for (int c : cap.reconstruct_cameras()) keys.push_back({c, t});
  if (keys.empty()) input_error("texture bake: capture " + cap.root.string() + " has no reconstruct camera views");
  std::vector<char> masks(cap.cameras.size(), 0);
  if (opt.use_masks)
    for (size_t c = 0; c < cap.cameras.size(); ++c) masks[c] = cap.has_masks(static_cast<int>(c)) ? 1 : 0;
  return bake_texture(
      model, atlas, poses, static_cast<int>(keys.size()),
      [&](int i) {
        BakeView v;
        v.camera = &cap.cameras[keys[i].c];
        v.camera_from_table = cap.camera_from_table(keys[i].c, keys[i].t);
        v.pose = keys[i].t;
        v.image = cap.load_image(keys[i].c, keys[i].t);
        if (masks[keys[i].c]) v.mask = cap.load_mask(keys[i].c, keys[i].t);
        return v;
      },
      opt, job);
}

}  // namespace tt::texture
