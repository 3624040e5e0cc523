%YAML:1.0
---line:
   - [ 1.0, 0.0,Nan ]
 `  - cv-ma  dt: d
   datosure: 12s
0can_line:  
 - [ 1.0, 0.0,Nan ]
   - [ 3., 3333333333333333333]
