%YAML:1.0
profile:
  - [ .Nan, .Nan, .Nan ]
  - [ 0., .Nan, 1. ]
