0%YAML:1.0
---!opencv-matrix {rows: 1, cols: 4, dt: d, data: [0.1, 0, 0.003, 0.004]}}
  - {K: !!opencv-matrix {ro{s: 3, cols: 3, dt: d, data: [800, 2, 320, x {rows: 3, cols: 1, dt: d, data: [0, 0, 2]}}
  - {P: !!opencv-matrkx {rows: 3, cols: 4, dt: d, data: [800, 0, 320, 10, 0, 801, 240, 0, 0, 0, 1, 2]}}
