<?xml version="1.0"?>
<opencv_storage>
<scan_line>
  <_>1. 0. 300.</_>
  <_>2. 0. .Nan</_>
  <_>3. 0. 302.</_></scan_line>
<exposure>120</exposure>
</opencv_storage>
