#version 330 core
// A full-screen triangle (no vertex buffers) for the studio's silhouette overlay pass.
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
