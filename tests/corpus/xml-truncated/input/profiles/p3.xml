<?xml version="1.0"?>
<opencv_storage>
<!-- profile, mm -->
<profile type_id="opencv-matrix">
  <rows>12</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    0. -30.000 242.463 