%YAML:1.0
# ECMD (Chen et al., T-IV 2024), left DAVIS346 frames + events + its IMU.
# The intrinsics and extrinsic below are typical DAVIS346 figures: replace
# them with the calibration that comes with the sequences you run.
imu: 1
num_of_cam: 1
imu_topic: "/DAVIS346_left/imu"
image0_topic: "/DAVIS346_left/image"
output_path: "~/e2vins_output/ecmd"
cam0_calib: "davis346_left.yaml"
image_width: 346
image_height: 260
estimate_extrinsic: 1
body_T_cam0: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [1., 0., 0., 0.,
          0., 1., 0., 0.,
          0., 0., 1., 0.,
          0., 0., 0., 1.]

acc_n: 0.1
gyr_n: 0.01
acc_w: 0.001
gyr_w: 0.0001
g_norm: 9.81

event_topic: "/DAVIS346_left/events"
dynamicity_mode: "events"

# feature tracker
max_cnt: 120            # max number of tracked features
min_dist: 20            # min distance between two features, px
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
