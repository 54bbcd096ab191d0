#version 330 core
// The studio's image-view overlay: the input image with the comparison of the input silhouette
// (mask) and the model's silhouette tinted per category. Every texture has its row 0 at the top
// of the image, stored at t = 0, and the target framebuffer is read the same way, so a pixel's
// texture coordinate is its fragment coordinate over the size.
uniform sampler2D u_image;
uniform sampler2D u_mask;
uniform sampler2D u_model;
uniform vec2 u_size;
uniform int u_has_image;
uniform int u_has_mask;
uniform int u_has_model;
uniform ivec3 u_show;      // both, input only (missing), model only (excess)
uniform vec3 u_col_both;
uniform vec3 u_col_missing;
uniform vec3 u_col_excess;
uniform vec3 u_col_mask;   // the input mask while there is no model
uniform float u_alpha;

out vec4 frag;

void main() {
  vec2 uv = gl_FragCoord.xy / u_size;
  vec3 c = (u_has_image == 1) ? texture(u_image, uv).rgb : vec3(0.15);
  bool in_mask = u_has_mask == 1 && texture(u_mask, uv).r > 0.5;
  bool in_model = u_has_model == 1 && texture(u_model, uv).r > 0.5;
  if (u_has_model == 0) {
    if (in_mask && u_show.y == 1) c = mix(c, u_col_mask, u_alpha);
  } else if (in_mask && in_model) {
    if (u_show.x == 1) c = mix(c, u_col_both, u_alpha);
  } else if (in_mask) {
    if (u_show.y == 1) c = mix(c, u_col_missing, u_alpha);
  } else if (in_model) {
    if (u_show.z == 1) c = mix(c, u_col_excess, u_alpha);
  }
  frag = vec4(c, 1.0);
}
