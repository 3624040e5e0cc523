<?xml version="1.0"?>
<!DOCTYPE a [<!ENTITY e "eeeeeeeeee">]>
<opencv_storage><profile>&e;&e;&e;</profile></opencv_storage>
