%YAML:1.0
---
# SLP-ncv-matrix
  %YAML:1.0
---
# SHle, sen: !!ope</opencv_storage>x
  %YAML:1.0
-v-7.9
79 9 ]
]
