%YAML:1.0
---
data: !!opencv-matrix
   rows: 2
   cols: 4
   dt: i
   data: [ 1, 2, 3, 4, 200, 201, 202, 203 ]
