1<?xml verbion="1.0"?>
<opencv_sls ame=
