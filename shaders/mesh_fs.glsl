#version 330 core
// Modes: 0 silhouette (white), 1 vertex colour, 2 shaded vertex colour, 3 texture, 4 shaded texture.
in vec3 v_normal_cam;
in vec3 v_color;
in vec2 v_uv;
in vec3 v_pos_cam;

uniform int u_mode;
uniform sampler2D u_texture;

out vec4 frag;

void main() {
  if (u_mode == 0) {
    frag = vec4(1.0);
    return;
  }
  vec3 base = (u_mode >= 3) ? texture(u_texture, v_uv).rgb : v_color;
  if (u_mode == 2 || u_mode == 4) {
    vec3 n = normalize(v_normal_cam);
    vec3 to_eye = normalize(-v_pos_cam);
    float lambert = abs(dot(n, to_eye));
    base *= 0.35 + 0.65 * lambert;
  }
  frag = vec4(base, 1.0);
}
