%YAML:1.0
---
profile: !!opencv-matrix
   rows: 0
   cols: 3
   dt: d
   data: [ ]
