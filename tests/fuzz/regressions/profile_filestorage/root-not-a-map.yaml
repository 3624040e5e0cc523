%YAML:1.0
-%--
# SL<?xmlP-2000 profile, sensor frame, mm   dt:or: YAM vLer