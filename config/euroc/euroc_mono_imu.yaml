%YAML:1.0
# EuRoC MAV (Burri et al., IJRR 2016), cam0 mono + IMU. No events: use the
# frames-to-events converter to add them, or run with dynamicity_mode residual.
imu: 1
num_of_cam: 1
imu_topic: "/imu0"
image0_topic: "/cam0/image_raw"
output_path: "~/e2vins_output/euroc"
cam0_calib: "cam0_pinhole.yaml"
image_width: 752
image_height: 480
estimate_extrinsic: 1
body_T_cam0: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
          0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
          -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
          0., 0., 0., 1.]

acc_n: 0.1
gyr_n: 0.01
acc_w: 0.001
gyr_w: 0.0001
g_norm: 9.81

event_topic: ""
dynamicity_mode: "residual"

# feature tracker
max_cnt: 150            # max number of tracked features
min_dist: 30            # min distance between two features, px
freq: 10                # publish rate of tracked features (Hz); 0 = every frame
F_threshold: 1.0        # RANSAC threshold of the fundamental-matrix check, px
show_track: 1           # publish the track image
flow_back: 1            # forward-backward KLT check

# optimization
max_solver_time: 0.04   # s per solve
max_num_iterations: 8
keyframe_parallax: 10.0 # px

estimate_td: 0
td: 0.0

# e2vins: event-based dynamicity
event_window: 0.03
event_momentum: 0.7
dyn_mask_thresh: 0.9
lambda_static: 0.3
lambda_event: 4.0
lambda_momentum: 0.1
alternating_max_iter: 3
alternating_converge: 0.9
margin_weight_thresh: 0.1
min_effective_features: 20
