%YAML:1.0
profile: { a: 1,  : 2 }
