%YAML:1.0
---
profile: !!opencv-matrix
   rows: 2000000000
   cols: 3
   dt: d
   data: [ 0., 1.5, 200. ]
