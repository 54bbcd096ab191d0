#pragma once
// How well a placed skeleton sits in the subject (issue 24, item 1): the share of points along
// its bones that project outside the input silhouettes of the reconstruct views at one frame. A
// hand placement that puts more of the skeleton outside than the automatic fit did is worth a
// word before the loop runs with it.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/body/skeleton.hpp"
#include "core/capture/capture.hpp"

namespace tt::body {

/// Share (0..1) of points spread along every bone (origin to tip, the root's bone included) that
/// fall outside a silhouette or the image in any camera with a mask in `masks` (indexed by
/// camera; empty entries are skipped), at frame `t`. 0 when no mask is given.
double share_outside_silhouettes(const Skeleton& s, const Eigen::VectorXd& pose, const capture::Capture& cap,
                                 const std::vector<cv::Mat>& masks, int t);

}  // namespace tt::body
