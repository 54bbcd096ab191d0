1<?xml version="1.0"?>
<opencv_storage>
<views>
ÿÿÿÿÿÿÿÿ  <_>
    <name>a.png</name>
    <P type_id="opencv-matrix"><rows>6</rows><cols>4</cols><dt>d</dt>
      <data>800. 0. 320. 10. 0. 800. 240. 0. 0. 0. 1. 2.</data></P></_></views>
</opencv_storage>
