palpate_study: 1
title: cam
backend: real
backend_params: {external: {perception: kinova}}
camera:
  host: rtsp://192.168.1.10
  depth: {width: 480, height: 270, fx: 360.013, fy: 360.013, cx: 243.872, cy: 137.922, min_range_m: 0.18, max_range_m: 3.0}
  color: {width: 1280, height: 720, fx: 1301.2, fy: 1300.8, cx: 633.5, cy: 361.0, distortion: [0.11, -0.23, 0.0004, -0.0011, 0.09]}
  depth_in_color_m: [-0.0195, -0.005, 0]
  base_from_camera: [1, 0, 0, 0.4, 0, -1, 0, 0, 0, 0, -1, 0.6, 0, 0, 0, 1]
  frames: 5
  timeout_s: 10
objects:
  - {name: mug, abbreviation: mug, capture: camera}
participants:
  - id: P01
