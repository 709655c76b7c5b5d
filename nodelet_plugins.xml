<library path="lib/libceiling_lamp_nav_nodelets">
</library>
