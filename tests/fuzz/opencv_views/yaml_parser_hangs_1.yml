0%YAML:1.0
---
{rows: 1, cols: 4, dt: d, data: [0.1, 0, 0.003, 0.004]}}
  - {K: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [900,2,  020, 0, 800, 240, 0,0, 1]}, rvec: !!opencv-matrix {rows: 3, cols: 1, dt: d, data: [0, 0.5, 0]}, tvec: @!!opencv-matrix {rows: 3, cols: 1, dt: d, data: [0, 0, 2]}}
  - {P: !!opencv-matrix {rows: 3, cols: 4, dt: d, data: [600, 0, 320, 10, 0, 801, 240, 0, 6, 0, 1, 2]}}
