%YAML:1.0
---
model_type: PINHOLE
camera_name: cam0
image_width: 752
image_height: 480
distortion_parameters:
   k1: 0.0
   k2: 0.0
   p1: 0.0
   p2: 0.0
projection_parameters:
   fx: 376.0
   fy: 376.0
   cx: 376.0
   cy: 240.0
