#pragma once
// The default tracking skeleton (paper Table 1 plus neck and head, 34 freedoms), shipped as
// assets/skeleton/default.json (derived from CMU subject 01 by `turntable make-skeleton`) and
// embedded in the binary. Root at the pelvis, table frame z up, metres, zero pose = rest pose.
#include "core/body/skeleton.hpp"

namespace tt::body {

/// The shipped default skeleton (parsed once, returned by copy).
Skeleton default_skeleton();

}  // namespace tt::body
