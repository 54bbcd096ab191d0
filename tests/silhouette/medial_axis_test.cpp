// The medial axis of a silhouette (the studio's snap-to-silhouette): the middle line of a limb.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/silhouette/medial_axis.hpp"

using namespace tt::silhouette;

TEST(MedialAxis, MiddleOfABarAndNearestPoint) {
  // A horizontal bar (an arm, rows 40..59) and a vertical one (a leg, columns 140..159).
  cv::Mat m(200, 240, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, cv::Rect(20, 40, 200, 20), cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Rect(140, 40, 20, 150), cv::Scalar(255), cv::FILLED);
  const cv::Mat a = medial_axis(m);
  ASSERT_EQ(a.type(), CV_8UC1);
  // Away from the ends and the junction the axis runs along the middle of each bar.
  for (int x : {40, 60, 100}) {
    int n = 0;
    double y = 0;
    for (int r = 0; r < a.rows; ++r)
      if (a.at<unsigned char>(r, x)) ++n, y += r;
    ASSERT_GE(n, 1) << x;
    EXPECT_LE(n, 2) << x;
    EXPECT_NEAR(y / n, 49.5, 1.0) << x;
  }
  // A joint dropped at the bar's upper edge goes to its middle, straight down.
  const auto p = nearest_axis_point(a, {70.0, 41.0}, 30);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), 70, 1.0);
  EXPECT_NEAR(p->y(), 49.5, 1.0);
  const auto q = nearest_axis_point(a, {150.3, 150.0}, 30);
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR(q->x(), 149.5, 1.0);
  // Nothing within reach: no snap.
  EXPECT_FALSE(nearest_axis_point(a, {60.0, 150.0}, 20).has_value());
  EXPECT_FALSE(nearest_axis_point(cv::Mat(), {0.0, 0.0}, 20).has_value());
}
