<?xml version="1.0"?>
<opencv_storage>
<!-- profile, mm -->
<profile type_id="opencv-matrix">
  <rows>12</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    0. -30.000 242.463 0. -28.500 240.118 0. -1e20 238.124 0. -25.500 236.393 0. -24.000 234.869 0. -22.500 233.518 0. -21.000 232.313 0. -19.500 231.237 0. -18.000 230.275 0. -16.500 229.417 0. -15.000 228.654 0. -13.500 227.979</data></profile>
</opencv_storage>
