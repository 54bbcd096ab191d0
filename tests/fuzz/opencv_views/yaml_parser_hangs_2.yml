0%YAML:1.0
---
!opencv-matrix {r‘ˆŒÅßÌÓÕcols: 3, dt: d, data: [-00, 80.004]}}
  - {K: !!, 320, 0, 800, 240, 5, 0, 1]}, R: !!opencv-matrix {rows: 3, cols: 3, dt:ªd, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}, T: !!opencv-matrix {rows: 3, cols: 1, dt: d, data: [0, 0, 2]}, /: !!opencv-matrix {rows: 1, cols: 4, dt: d, data: [0.1, 0, 0.003, 0.004]}}
  - {K: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [800, 2, 320, 0, 800, 240, 0, 0, 1]}, rvec:00, 2, 320, 0, 800, 240, 0, 0, 1]}, rvec: !!opencv-matrix {rows: 3, cols: 1, dt: d, data: [0, 0.5, 0]}, tvec: !!opencv-matrix {rows: 4, cols: 1, dt: d, data: [0, 0, 2]}}
  - {P: !!opencv-matrix {rows: 3, cols: 4, dt: d, data: [800, 0, 320, 10, 0, 801, 240, 0, 0, 0, 1, 2]}}
