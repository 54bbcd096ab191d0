#pragma once
// GLM at the GL-facing edge: the pipeline's math is Eigen (double, column vectors, OpenCV
// camera axes); matrices and vectors handed to GL (shader uniforms, the studio's look-at
// camera) are GLM's. These convert between the two, element by element (both column-major).
#include <Eigen/Core>
#include <glm/mat4x4.hpp>

namespace tt::render {

/// A 4x4 transform as GL's single-precision uniform matrix.
inline glm::mat4 to_glm(const Eigen::Matrix4d& m) {
  glm::mat4 g;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) g[c][r] = static_cast<float>(m(r, c));
  return g;
}

/// A GLM double matrix (glm::lookAt's, for one) as Eigen's.
inline Eigen::Matrix4d from_glm(const glm::dmat4& g) {
  Eigen::Matrix4d m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m(r, c) = g[c][r];
  return m;
}

}  // namespace tt::render
