#version 330 core
// Projects points with a calibrated OpenCV camera: X_cam = model_view * X, then
// x_n = X_cam.xy / z, OpenCV distortion per vertex, pixels u = fx x + s y + cx, v = fy y + cy,
// and pixel centres at integers. NDC y grows with v, so glReadPixels returns rows top-down.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec2 a_uv;

uniform mat4 u_model_view;
uniform vec4 u_intrinsics;  // fx, fy, cx, cy
uniform float u_skew;
uniform vec2 u_size;        // width, height in pixels
uniform vec2 u_near_far;
uniform float u_dist[12];
uniform int u_ndist;

out vec3 v_normal_cam;
out vec3 v_color;
out vec2 v_uv;
out vec3 v_pos_cam;

vec2 distort(vec2 p) {
  float r2 = dot(p, p);
  float r4 = r2 * r2;
  float r6 = r4 * r2;
  float radial = (1.0 + u_dist[0] * r2 + u_dist[1] * r4 + u_dist[4] * r6) /
                 (1.0 + u_dist[5] * r2 + u_dist[6] * r4 + u_dist[7] * r6);
  float xd = p.x * radial + 2.0 * u_dist[2] * p.x * p.y + u_dist[3] * (r2 + 2.0 * p.x * p.x) +
             u_dist[8] * r2 + u_dist[9] * r4;
  float yd = p.y * radial + u_dist[2] * (r2 + 2.0 * p.y * p.y) + 2.0 * u_dist[3] * p.x * p.y +
             u_dist[10] * r2 + u_dist[11] * r4;
  return vec2(xd, yd);
}

void main() {
  vec4 pc = u_model_view * vec4(a_pos, 1.0);
  v_pos_cam = pc.xyz;
  v_normal_cam = mat3(u_model_view) * a_normal;
  v_color = a_color;
  v_uv = a_uv;
  float z = max(pc.z, 1e-6);
  vec2 xn = pc.xy / z;
  if (u_ndist > 0) xn = distort(xn);
  float u = u_intrinsics.x * xn.x + u_skew * xn.y + u_intrinsics.z;
  float v = u_intrinsics.y * xn.y + u_intrinsics.w;
  float ndc_x = (u + 0.5) / u_size.x * 2.0 - 1.0;
  float ndc_y = (v + 0.5) / u_size.y * 2.0 - 1.0;
  float n = u_near_far.x, f = u_near_far.y;
  float clip_z = (f + n) / (f - n) * pc.z - 2.0 * f * n / (f - n);
  gl_Position = vec4(ndc_x * pc.z, ndc_y * pc.z, clip_z, pc.z);
}
