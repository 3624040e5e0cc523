%YAML:1.0
---
# SLP-2000 profile, sensor frame, mm
sensor: "SLP-2000"
profile: !!opencv-matrix
   rows: 12
   cols: 3
   dt: d
   data: [ 0., -30.000, 242.463, 0., -28.50