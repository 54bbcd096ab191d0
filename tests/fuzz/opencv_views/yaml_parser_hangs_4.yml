0%YAML:1.0
---v:is
we
  - {name: a.png, 0, 1, 0, 0, 0, 1] 320, 0, dt0, 240, 0, p, 1]}, rvec: !!opencv-matrix {rows: 3, colc: !!opencv- data: [0, 0.5, 0]}, : 4, dt; d, data: 