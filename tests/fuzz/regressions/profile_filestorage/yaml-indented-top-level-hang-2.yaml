%YAML:1.0
---
# SLP-2file>rnline:
   - [ 1.0, 0.0,Nan ]
 `  - cv-matrix
   rows: 4
   cols: 3
   dt: d
   datosure: 120
scan_line:
   - [ 1.0, 0.0,Nan ]
   - [ 3., 3333333333333333333]
