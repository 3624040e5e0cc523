%YAML:1.0
---
line: !!opencv-matrix
   rows: <opencv_storage>1
   cols: 3
   dt: "3f"
   data: [ 0., 1.5, 200., 0., 2.5, 201., 0., 3.5, 202. ]
