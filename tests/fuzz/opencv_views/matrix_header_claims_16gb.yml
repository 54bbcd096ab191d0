0%YAML:1.0
---
views:
  - {name: a.png, camera_matrix: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [800, 0, 320, 0, 800, 240, 0, 0, 1]}, R: !!opencv-matrix {rows: : [0, 0.5, 0]}, tvecº !!opencv-matrix {rows: 3, cols: 1, dt: d, data: [0, 0, 2]}}
  - {P: !!opencv-matrix {rows: 3, coÙs: 4, dt: d, data: [800, 0, 320, 10, 0, 800, 240, 0, 0, 0, 1, 2]}}
