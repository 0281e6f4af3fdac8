#include "initializer_replay.h"

#include <cmath>
#include <map>

#include "e2vins/estimator/initialization.h"
#include "window_imu.h"

namespace e2vins {
namespace init_sim {

InitializerReplay replayInitializer(const std::vector<FeatureFrame>& frames, const std::vector<ImuSample>& imu,
                                    const Config& config) {
  InitializerReplay out;
  std::vector<double> times;
  for (const FeatureFrame& f : frames) times.push_back(f.t);
  const auto pre = preintegrateWindow(times, imu, config);

  // The estimator's feature selection: cam0, finite, and with events not
  // the tracks whose newest dynamicity flags them as moving.
  std::map<int64_t, double> newest_dynamicity;
  for (const FeatureFrame& f : frames)
    for (const FeatureObservation& o : f.features) newest_dynamicity[o.id] = o.dynamicity;
  const bool use_events = config.dynamicity_mode == DynamicityMode::kEvents && !frames.empty() &&
                          frames.back().dynamicity_may_veto;
  std::vector<InitFrame> init(frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    init[k].t = frames[k].t + config.td;
    init[k].preintegration = pre[k];
    for (const FeatureObservation& o : frames[k].features) {
      if (o.camera != 0 || !std::isfinite(o.x) || !std::isfinite(o.y)) continue;
      if (use_events && newest_dynamicity[o.id] > config.dyn_mask_thresh) continue;
      init[k].features[o.id] = Eigen::Vector2d(o.x, o.y);
    }
  }

  // The estimator's options: pixel gates through the focal length.
  const double focal = config.cameras.empty() || !config.cameras[0].model ? 460.0
                                                                          : config.cameras[0].model->focalLength();
  InitOptions options;
  options.min_parallax = 30.0 / focal;
  options.max_reprojection_error = 3.0 / focal;
  options.g_norm = config.g_norm;
  const Eigen::Matrix4d T_bc = config.cameras.at(0).body_T_cam;
  InitResult result;
  if (!initializeMonocularVio(init, T_bc.block<3, 3>(0, 0), T_bc.block<3, 1>(0, 3), options, &result,
                              &out.reason))
    return out;
  out.window.resize(frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    out.window[k].t = frames[k].t;
    out.window[k].p = result.p_wb[k];
    out.window[k].q = result.q_wb[k];
  }
  out.sfm_rms_px = result.sfm_reprojection_rms * focal;
  out.ok = true;
  return out;
}

}  // namespace init_sim
}  // namespace e2vins
