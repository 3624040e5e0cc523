<?xml version="1.0"?>
<opencv_storage><!--
<a type_id="binary">AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA</a>
</opencv_storage>
