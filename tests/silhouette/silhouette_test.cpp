// Signed distance fields, sampling, masks metrics, segmentation and the capture-level stage.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/capture/capture.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/silhouette/segmentation.hpp"
#include "core/silhouette/silhouette.hpp"
#include "core/util/error.hpp"
#include "tests/fronto_capture.hpp"
#include "tests/test_support.hpp"

using namespace tt;
using namespace tt::silhouette;
namespace fs = std::filesystem;

namespace {

cv::Mat disc_mask(int w, int h, cv::Point c, int r) {
  cv::Mat m = cv::Mat::zeros(h, w, CV_8UC1);
  cv::circle(m, c, r, cv::Scalar(255), cv::FILLED, cv::LINE_8);
  return m;
}

// A figure drawn over a backdrop: the colour image (anti-aliased) and its true mask. `shift`
// moves the figure, `arms_out` opens a gap between the arm and the body (a true hole).
struct Figure {
  cv::Mat image, mask;
};

// Draws the figure 3x supersampled and composites its box-filtered coverage over img (true
// anti-aliasing); the true mask is coverage >= 1/2.
void draw_figure(cv::Mat& img, cv::Mat& mask, cv::Point2f o, float s, bool arms_out) {
  struct Part {
    std::vector<cv::Point2f> poly;
    cv::Scalar bgr;
  };
  constexpr int kSs = 3;
  auto P = [&](float x, float y) { return cv::Point2f(o.x + s * x, o.y + s * y); };
  const cv::Scalar skin(120, 150, 205);
  std::vector<Part> parts = {
      {{P(-40, 0), P(40, 0), P(45, 130), P(-45, 130)}, cv::Scalar(40, 40, 190)},        // shirt
      {{P(-42, 130), P(-4, 130), P(-10, 300), P(-38, 300)}, cv::Scalar(70, 65, 60)},    // left leg
      {{P(4, 130), P(42, 130), P(38, 300), P(10, 300)}, cv::Scalar(70, 65, 60)},        // right leg
      {{P(-44, 300), P(-6, 300), P(-6, 315), P(-50, 315)}, cv::Scalar(235, 235, 235)},  // shoes
      {{P(6, 300), P(44, 300), P(50, 315), P(6, 315)}, cv::Scalar(235, 235, 235)},
      {{P(-8, -12), P(8, -12), P(8, 2), P(-8, 2)}, skin},                               // neck
  };
  if (arms_out) {
    parts.push_back({{P(-40, 5), P(-28, 15), P(-75, 120), P(-88, 112)}, skin});
    parts.push_back({{P(40, 5), P(28, 15), P(75, 120), P(88, 112)}, skin});
    // The left hand rests on the hip: a closed gap between arm and body (a true hole).
    parts.push_back({{P(-88, 112), P(-75, 120), P(-40, 122), P(-42, 110)}, skin});
  } else {
    parts.push_back({{P(-40, 5), P(-54, 8), P(-56, 125), P(-44, 125)}, skin});
    parts.push_back({{P(40, 5), P(54, 8), P(56, 125), P(44, 125)}, skin});
  }
  const cv::Size big(img.cols * kSs, img.rows * kSs);
  cv::Mat colour(big, CV_8UC3, cv::Scalar(0, 0, 0)), cover(big, CV_8UC1, cv::Scalar(0));
  auto fill = [&](const std::vector<cv::Point2f>& poly, const cv::Scalar& c) {
    std::vector<cv::Point> ip;
    for (const auto& q : poly) ip.emplace_back(cvRound(q.x * kSs), cvRound(q.y * kSs));
    cv::fillPoly(colour, std::vector<std::vector<cv::Point>>{ip}, c);
    cv::fillPoly(cover, std::vector<std::vector<cv::Point>>{ip}, cv::Scalar(255));
  };
  for (const auto& p : parts) fill(p.poly, p.bgr);
  auto ellipse = [&](cv::Point2f c, float ax, float ay, double a0, double a1, const cv::Scalar& col) {
    const cv::Point ci(cvRound(c.x * kSs), cvRound(c.y * kSs));
    const cv::Size ax_i(cvRound(ax * kSs), cvRound(ay * kSs));
    cv::ellipse(colour, ci, ax_i, 0, a0, a1, col, cv::FILLED);
    cv::ellipse(cover, ci, ax_i, 0, a0, a1, cv::Scalar(255), cv::FILLED);
  };
  ellipse(P(0, -40), 24 * s, 30 * s, 0, 360, skin);                       // head
  ellipse(P(0, -50), 25 * s, 22 * s, 180, 360, cv::Scalar(25, 25, 30));  // dark hair on top
  cv::Mat cf, af;
  colour.convertTo(cf, CV_32FC3, 1.0 / 255.0);
  cv::resize(cf, cf, img.size(), 0, 0, cv::INTER_AREA);  // premultiplied colour (black outside)
  cover.convertTo(af, CV_32FC1, 1.0 / 255.0);
  cv::resize(af, af, img.size(), 0, 0, cv::INTER_AREA);  // coverage
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const float a = af.at<float>(y, x);
      if (a <= 0.f) continue;
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      const cv::Vec3f& c = cf.at<cv::Vec3f>(y, x);
      for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<std::uint8_t>(p[k] * (1.f - a) + 255.f * c[k]);
      if (a >= 0.5f) mask.at<std::uint8_t>(y, x) = 255;
    }
}

// Backdrop of a key colour with a vertical shading gradient, a turntable disc and sensor noise.
cv::Mat keyed_backdrop(int w, int h, cv::Vec3f key_bgr, unsigned seed) {
  cv::Mat img(h, w, CV_8UC3);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 4.f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float shade = 0.65f + 0.35f * static_cast<float>(h - y) / static_cast<float>(h) - 0.1f * std::abs(x - w / 2.f) / w;
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<std::uint8_t>(key_bgr[c] * shade + noise(rng));
    }
  cv::ellipse(img, cv::Point(w / 2, h - 60), cv::Size(w / 3, 40), 0, 0, 360, cv::Scalar(key_bgr[0] * 0.8, key_bgr[1] * 0.8, key_bgr[2] * 0.8),
              cv::FILLED, cv::LINE_AA);
  return img;
}

Figure keyed_figure(cv::Vec3f key_bgr, cv::Point2f o, bool arms_out, unsigned seed) {
  Figure f;
  f.image = keyed_backdrop(800, 600, key_bgr, seed);
  f.mask = cv::Mat::zeros(600, 800, CV_8UC1);
  draw_figure(f.image, f.mask, o, 1.4f, arms_out);
  return f;
}

}  // namespace

TEST(SignedDistance, NegativeInsidePositiveOutsideZeroBetweenPixels) {
  cv::Mat r = cv::Mat::zeros(150, 200, CV_8UC1);
  r(cv::Rect(60, 45, 80, 60)).setTo(255);  // columns 60..139, rows 45..104
  const cv::Mat s = signed_distance(r);
  EXPECT_FLOAT_EQ(s.at<float>(75, 139), -0.5f);  // last inside pixel on the row
  EXPECT_FLOAT_EQ(s.at<float>(75, 140), 0.5f);   // first outside pixel
  EXPECT_FLOAT_EQ(s.at<float>(75, 120), -19.5f);
  EXPECT_NEAR(s.at<float>(30, 160), std::hypot(21.0, 15.0) - 0.5, 1e-3);  // Euclidean, off the corner
  const Silhouette rs = Silhouette::from_mask(r);
  EXPECT_NEAR(rs.sample(139.5, 75), 0.0, 1e-5);
  EXPECT_NEAR(rs.sample(120.25, 75), -19.25, 1e-5);  // bilinear between pixel centres
  const cv::Mat m = disc_mask(200, 150, {100, 75}, 40);
  const Silhouette sil = Silhouette::from_mask(m);
  EXPECT_LT(sil.sample(100, 75), -38.f);  // deep inside
  EXPECT_GT(sil.sample(5, 5), 50.f);      // far outside
  // Grown by N: sdf - N, same mask as a dilation by N.
  const Silhouette g = sil.grown(5.f);
  EXPECT_NEAR(g.sample(120, 75), sil.sample(120, 75) - 5.0, 1e-5);
  cv::Mat dil;
  cv::dilate(m, dil, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(11, 11)));
  EXPECT_GT(iou(g.mask(), dil), 0.97);
  EXPECT_EQ(sil.mask().size(), m.size());
  EXPECT_EQ(xor_count(sil.mask(), m), 0);
}

TEST(SignedDistance, SamplingOutsideTheImageIsOutsideAndLipschitz) {
  // The subject touches the left border: just outside the image it must count as outside.
  cv::Mat m = cv::Mat::zeros(100, 120, CV_8UC1);
  cv::rectangle(m, cv::Rect(0, 30, 40, 40), cv::Scalar(255), cv::FILLED);
  const Silhouette sil = Silhouette::from_mask(m);
  EXPECT_LT(sil.sample(0, 50), 0.f);
  EXPECT_GT(sil.sample(-1.0, 50), 0.f);
  EXPECT_GT(sil.sample(-500.0, -500.0), 600.f);
  EXPECT_GT(sil.sample(60, 500), 300.f);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-60, 180);
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const double u = U(rng), v = U(rng), du = (U(rng) - 60) * 0.02, dv = (U(rng) - 60) * 0.02;
    const double d = std::hypot(du, dv);
    if (d < 1e-3) continue;
    worst = std::max(worst, std::abs(sil.sample(u + du, v + dv) - sil.sample(u, v)) / d);
  }
  EXPECT_LT(worst, 1.5);  // the bound the hull's cell classification relies on
}

TEST(MaskMetrics, XorAndIou) {
  const cv::Mat a = disc_mask(50, 50, {25, 25}, 10), b = disc_mask(50, 50, {27, 25}, 10);
  EXPECT_EQ(xor_count(a, a), 0);
  EXPECT_DOUBLE_EQ(iou(a, a), 1.0);
  EXPECT_GT(xor_count(a, b), 0);
  EXPECT_NEAR(xor_fraction(a, b), static_cast<double>(xor_count(a, b)) / 2500.0, 1e-12);
  EXPECT_LT(iou(a, b), 1.0);
  EXPECT_THROW(iou(a, cv::Mat::zeros(10, 10, CV_8UC1)), InputError);
}

TEST(Segmentation, BlueBackdropKeyIouAbove098) {
  for (int variant = 0; variant < 2; ++variant) {
    const Figure f = keyed_figure({200, 95, 30}, {400.f + 60 * variant, 200.f}, variant == 1, 7 + variant);
    const auto key = learn_key_color(f.image);
    ASSERT_TRUE(key.has_value());
    EXPECT_EQ(key->name(), "blue");
    const cv::Mat m = segment_image(f.image, {}, key);
    const double j = iou(m, f.mask);
    std::printf("[segment] blue key, variant %d: IoU %.4f (hue %.0f +- %.0f deg)\n", variant, j, key->hue_deg, key->hue_tol_deg);
    EXPECT_GT(j, 0.98);
  }
  // The arm-to-body gap of variant 1 is a real hole and must stay open.
  const Figure f = keyed_figure({200, 95, 30}, {460.f, 200.f}, true, 8);
  const cv::Mat m = segment_image(f.image, {}, learn_key_color(f.image));
  const cv::Point gap(cvRound(460 - 1.4 * 55), cvRound(200 + 1.4 * 90));
  EXPECT_EQ(f.mask.at<std::uint8_t>(gap), 0);
  EXPECT_EQ(m.at<std::uint8_t>(gap), 0);
}

TEST(Segmentation, GreenBackdropKey) {
  const Figure f = keyed_figure({60, 180, 40}, {380.f, 210.f}, false, 11);
  const auto key = learn_key_color(f.image);
  ASSERT_TRUE(key.has_value());
  EXPECT_EQ(key->name(), "green");
  const double j = iou(segment_image(f.image, {}, key), f.mask);
  std::printf("[segment] green key: IoU %.4f\n", j);
  EXPECT_GT(j, 0.98);
}

TEST(Segmentation, CleanPlateDifferenceIouAbove098) {
  // A cluttered, unsaturated background (no key colour) with a clean plate.
  cv::Mat bg(600, 800, CV_8UC3);
  cv::randu(bg, cv::Scalar(90, 90, 90), cv::Scalar(140, 140, 140));
  cv::GaussianBlur(bg, bg, cv::Size(0, 0), 6);
  for (int i = 0; i < 30; ++i)
    cv::rectangle(bg, cv::Rect(27 * i % 760, 41 * i % 560, 40, 30), cv::Scalar(60 + 3 * i, 120, 200 - 4 * i), cv::FILLED);
  EXPECT_FALSE(learn_key_color(bg).has_value());
  cv::Mat img = bg.clone(), truth = cv::Mat::zeros(600, 800, CV_8UC1);
  draw_figure(img, truth, {400.f, 200.f}, 1.4f, true);
  cv::Mat noisy;
  cv::Mat n(img.size(), CV_16SC3);
  cv::randn(n, 0, 3);
  img.convertTo(noisy, CV_16SC3);
  noisy += n;
  noisy.convertTo(img, CV_8UC3);
  const cv::Mat seg = segment_image(img, bg, std::nullopt);
  const double j = iou(seg, truth);
  std::printf("[segment] clean plate: IoU %.4f\n", j);
  cv::imwrite((test::output_dir() / "segment_clean_plate.png").string(), seg);
  cv::Mat err;
  cv::bitwise_xor(seg, truth, err);
  cv::imwrite((test::output_dir() / "segment_clean_plate_xor.png").string(), err);
  EXPECT_GT(j, 0.98);
}

TEST(Segmentation, CleanUpKeepsLargestComponentsAndFillsSmallHoles) {
  cv::Mat m = cv::Mat::zeros(200, 200, CV_8UC1);
  cv::rectangle(m, cv::Rect(50, 50, 100, 100), cv::Scalar(255), cv::FILLED);
  cv::circle(m, {100, 100}, 4, cv::Scalar(0), cv::FILLED);   // small hole
  cv::rectangle(m, cv::Rect(5, 5, 3, 3), cv::Scalar(255), cv::FILLED);  // speck
  const cv::Mat c = clean_mask(m);
  EXPECT_EQ(c.at<std::uint8_t>(100, 100), 255);
  EXPECT_EQ(c.at<std::uint8_t>(6, 6), 0);
  EXPECT_EQ(c.at<std::uint8_t>(60, 60), 255);
}

// A binary subject standing on a 10 px strip along the bottom: the strip goes, under the
// subject's feet too, and the subject stays exactly.
TEST(Segmentation, BorderStripIsCutFromUnderTheSubjectExactly) {
  cv::Mat m = cv::Mat::zeros(200, 300, CV_8UC1);
  m(cv::Rect(0, 190, 300, 10)).setTo(255);    // the strip
  m(cv::Rect(100, 50, 60, 140)).setTo(255);   // the subject, on the strip
  m(cv::Rect(160, 186, 12, 4)).setTo(255);    // a toe over the strip's edge
  cv::Mat truth = m.clone();
  truth(cv::Rect(0, 190, 300, 10)).setTo(0);
  std::vector<DroppedRegion> dropped;
  const cv::Mat out = remove_border_strips(m, 15, 0.2, &dropped);
  EXPECT_EQ(xor_count(out, truth), 0);
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0].reason, DroppedRegion::Reason::kBorderStrip);
  EXPECT_EQ(dropped[0].side, "bottom");
  EXPECT_EQ(dropped[0].pixels, 3000);
  EXPECT_EQ(dropped[0].box, cv::Rect(0, 190, 300, 10));
  // A leg cut by the border is deep, a hand on the border is short: neither is a strip.
  cv::Mat legs = cv::Mat::zeros(200, 300, CV_8UC1);
  legs(cv::Rect(100, 50, 60, 150)).setTo(255);
  legs(cv::Rect(0, 120, 6, 20)).setTo(255);
  dropped.clear();
  EXPECT_EQ(xor_count(remove_border_strips(legs, 15, 0.2, &dropped), legs), 0);
  EXPECT_TRUE(dropped.empty());
}

namespace {

// Dark (not key-coloured) strips along the bottom (rows h-depth_b..h-1) and left borders.
void draw_strips(cv::Mat& img, int depth_b, int depth_l) {
  if (depth_b > 0) img(cv::Rect(0, img.rows - depth_b, img.cols, depth_b)).setTo(cv::Scalar(28, 30, 32));
  if (depth_l > 0) img(cv::Rect(0, 0, depth_l, img.rows)).setTo(cv::Scalar(28, 30, 32));
}

const DroppedRegion* find_drop(const SegmentResult& r, DroppedRegion::Reason why, const std::string& side = "") {
  for (const auto& d : r.dropped)
    if (d.reason == why && d.side == side) return &d;
  return nullptr;
}

}  // namespace

// The figure is drawn large (1.8 x) so that its anti-aliased outline costs under 1% of Jaccard.
TEST(Segmentation, StripsAlongBottomAndLeftOneTouchingTheFeetAreDropped) {
  constexpr int kW = 1000, kH = 760, kBottom = 14, kLeft = 12;
  constexpr float kScale = 1.8f;
  const auto figure = [&](bool strips) {
    Figure f;
    f.image = keyed_backdrop(kW, kH, {200, 95, 30}, 31);
    if (strips) draw_strips(f.image, kBottom, kLeft);
    f.mask = cv::Mat::zeros(kH, kW, CV_8UC1);
    // The shoes' soles (figure y = 315) end on the strip's top edge.
    draw_figure(f.image, f.mask, {500.f, static_cast<float>(kH - kBottom) - kScale * 315.f}, kScale, true);
    return f;
  };
  const Figure f = figure(true), plain = figure(false);
  const SegmentResult r = segment_image_report(f.image, {}, learn_key_color(f.image));
  const double j = iou(r.mask, f.mask), j_plain = iou(segment_image(plain.image, {}, learn_key_color(plain.image)), plain.mask);
  std::printf("[segment] strips bottom %d px and left %d px, touching the feet: Jaccard %.4f (without strips %.4f)\n", kBottom,
              kLeft, j, j_plain);
  cv::Mat err;
  cv::bitwise_xor(r.mask, f.mask, err);
  cv::imwrite((test::output_dir() / "segment_strips_xor.png").string(), err);
  EXPECT_GE(j, 0.99);
  EXPECT_GE(j, j_plain - 0.001);  // the strips cost the subject nothing
  EXPECT_EQ(cv::countNonZero(r.mask(cv::Rect(0, 0, kLeft + 2, kH))), 0);                  // left strip gone
  EXPECT_EQ(cv::countNonZero(r.mask(cv::Rect(0, kH - kBottom + 2, kW, kBottom - 2))), 0);  // bottom strip gone
  const DroppedRegion* b = find_drop(r, DroppedRegion::Reason::kBorderStrip, "bottom");
  const DroppedRegion* l = find_drop(r, DroppedRegion::Reason::kBorderStrip, "left");
  ASSERT_TRUE(b && l);
  EXPECT_EQ(r.dropped.size(), 2u);
  // Together exactly the strips' pixels, give or take the anti-aliased row under the soles.
  EXPECT_NEAR(b->pixels + l->pixels, kW * kBottom + kLeft * (kH - kBottom), 0.01 * kW * kBottom);
  EXPECT_EQ(l->box, cv::Rect(0, 0, kLeft, kH));
  EXPECT_EQ(b->box.y + b->box.height, kH);
  // Without strip removal the strips are part of the silhouette (what this fixes).
  SegmentOptions keep;
  keep.strip_max_depth_fraction = 0;
  EXPECT_LT(iou(segment_image(f.image, {}, learn_key_color(f.image), keep), f.mask), 0.85);
}

TEST(Segmentation, SeparateBlobIsDroppedAndReported) {
  Figure f = keyed_figure({200, 95, 30}, {360.f, 150.f}, false, 33);
  cv::circle(f.image, {700, 300}, 38, cv::Scalar(40, 40, 190), cv::FILLED);  // clutter, far from the figure
  cv::circle(f.image, {470, 250}, 5, cv::Scalar(40, 40, 190), cv::FILLED);   // a speck near it
  const auto key = learn_key_color(f.image);
  const SegmentResult r = segment_image_report(f.image, {}, key);
  const double j = iou(r.mask, f.mask);
  std::printf("[segment] separate blob: Jaccard %.4f, %zu regions dropped\n", j, r.dropped.size());
  EXPECT_GE(j, 0.99);
  EXPECT_EQ(r.mask.at<std::uint8_t>(300, 700), 0);
  EXPECT_EQ(r.mask.at<std::uint8_t>(250, 470), 0);
  ASSERT_EQ(r.dropped.size(), 2u);
  int big = 0, small = 0;
  for (const auto& d : r.dropped) {
    EXPECT_EQ(d.reason, DroppedRegion::Reason::kSeparateComponent);
    (d.pixels > 1000 ? big : small) = d.pixels;
  }
  EXPECT_NEAR(big, M_PI * 38 * 38, 0.03 * M_PI * 38 * 38);
  EXPECT_NEAR(small, M_PI * 5 * 5, 0.3 * M_PI * 5 * 5);
  // The blob is more than 5% of the figure: only its distance drops it (the old rule kept it).
  EXPECT_EQ(keep_largest_components(key_foreground(f.image, *key), 0.05).at<std::uint8_t>(300, 700), 255);
}

TEST(Segmentation, HandNearOrOnTheBorderIsKept) {
  constexpr int kW = 1000, kH = 760;
  constexpr float kScale = 1.8f;
  // The right hand (figure x = 88) ends 4 px from the border, on the border, and on a 10 px
  // strip along the right border (which goes).
  for (const int variant : {0, 1, 2}) {
    const float tip = variant == 0 ? kW - 5.f : variant == 1 ? kW + 2.f : kW - 10.f;
    Figure f;
    f.image = keyed_backdrop(kW, kH, {200, 95, 30}, 40 + variant);
    if (variant == 2) f.image(cv::Rect(kW - 10, 0, 10, kH)).setTo(cv::Scalar(28, 30, 32));
    f.mask = cv::Mat::zeros(kH, kW, CV_8UC1);
    draw_figure(f.image, f.mask, {tip - kScale * 88.f, 140.f}, kScale, true);
    const SegmentResult r = segment_image_report(f.image, {}, learn_key_color(f.image));
    const cv::Rect hand(kW - 60, 0, 60, kH);
    const double hand_kept = static_cast<double>(cv::countNonZero(r.mask(hand) & f.mask(hand))) / cv::countNonZero(f.mask(hand));
    std::printf("[segment] hand near the border, variant %d: Jaccard %.4f, hand kept %.3f\n", variant, iou(r.mask, f.mask), hand_kept);
    EXPECT_GE(iou(r.mask, f.mask), 0.99) << variant;
    EXPECT_GE(hand_kept, 0.97) << variant;
    if (variant < 2) {
      EXPECT_TRUE(r.dropped.empty()) << variant;
    } else {
      ASSERT_EQ(r.dropped.size(), 1u);
      EXPECT_EQ(r.dropped[0].side, "right");
      EXPECT_NEAR(r.dropped[0].pixels, 10 * kH, 0.01 * 10 * kH);
    }
  }
}

namespace {

capture::Capture make_capture(const fs::path& root, bool keyed, bool with_background, cv::Mat* truth0 = nullptr) {
  capture::Capture cap = test::fronto_capture(root, {"L", "R"}, 800, 600, 700, 2);
  cv::Mat plain(600, 800, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int c = 0; c < 2; ++c) {
    for (int t = 0; t < 2; ++t) {
      cv::Mat img = keyed ? keyed_backdrop(800, 600, {200, 95, 30}, 20 + 2 * c + t) : plain.clone();
      cv::Mat truth = cv::Mat::zeros(600, 800, CV_8UC1);
      draw_figure(img, truth, {380.f + 20 * t, 210.f}, 1.3f, c == 1);
      if (truth0 && c == 0 && t == 0) *truth0 = truth;
      capture::write_image(cap, c, t, img);
    }
  }
  if (with_background) {
    fs::create_directories(root / "background");
    for (int c = 0; c < 2; ++c) EXPECT_TRUE(cv::imwrite(cap.background_path(c).string(), plain));
  }
  return capture::read_capture(root);
}

}  // namespace

TEST(SegmentCapture, WritesMasksWithTheKeyAndLoadsThem) {
  test::TempDir dir;
  cv::Mat truth;
  const capture::Capture cap = make_capture(dir.path(), true, false, &truth);
  std::vector<double> fractions;
  JobContext ctx;
  ctx.on_progress = [&](const ProgressInfo& p) { fractions.push_back(p.fraction); };
  const SegmentReport rep = segment_capture(cap, {}, false, {}, ctx);
  EXPECT_EQ(rep.written, 4);
  ASSERT_EQ(rep.cameras.size(), 2u);
  EXPECT_EQ(rep.cameras[0].source, MaskSource::kKey);
  EXPECT_EQ(rep.cameras[0].key, "blue");
  EXPECT_FALSE(fractions.empty());
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
  EXPECT_TRUE(cap.has_masks(0));
  EXPECT_TRUE(cap.has_masks(1));
  EXPECT_GT(iou(cap.load_mask(0, 0), truth), 0.98);
  // No temporary files left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir.path() / "masks"))
    if (e.is_regular_file()) {
      EXPECT_EQ(e.path().extension(), ".png") << e.path();
    }
  // A second run skips cameras that have masks; the silhouettes now come from masks/.
  const SegmentReport again = segment_capture(cap, {}, false, {}, {});
  EXPECT_EQ(again.written, 0);
  EXPECT_TRUE(again.cameras[0].skipped);
  const SilhouetteSet set = load_silhouettes(cap, {0, 1}, {0, 1}, 3.f, {}, {});
  EXPECT_EQ(set.sources[0], MaskSource::kMasks);
  EXPECT_FLOAT_EQ(set.at(1, 1)->grow_px(), 3.f);
  EXPECT_EQ(set.at(0, 0)->width(), 800);
}

TEST(SegmentCapture, CleanPlateIsUsedWhenPresent) {
  test::TempDir dir;
  cv::Mat truth;
  const capture::Capture cap = make_capture(dir.path(), false, true, &truth);
  const SegmentReport rep = segment_capture(cap, {0}, false, {}, {});
  EXPECT_EQ(rep.cameras[0].source, MaskSource::kBackground);
  EXPECT_GT(iou(cap.load_mask(0, 0), truth), 0.98);
}

TEST(SegmentCapture, NoBackgroundAndNoKeyIsAClearError) {
  test::TempDir dir;
  const capture::Capture cap = make_capture(dir.path(), false, false);
  try {
    segment_capture(cap, {}, false, {}, {});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("camera L"), std::string::npos) << msg;
    EXPECT_NE(msg.find("key colour"), std::string::npos) << msg;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "masks"));  // nothing half-written
  EXPECT_THROW(load_silhouettes(cap, {0}, {0}, 0.f, {}, {}), InputError);
}
