%YAML:1.0
---
model_type: PINHOLE
camera_name: davis346_left
image_width: 346
image_height: 260
distortion_parameters:
   k1: -0.39
   k2: 0.17
   p1: 0.0
   p2: 0.0
projection_parameters:
   fx: 260.0
   fy: 260.0
   cx: 173.0
   cy: 130.0
