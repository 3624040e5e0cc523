<?xml version="1.0"?>
<opencv_storage>
<a type_id="binary">AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA</a>
</opencv_storage>
