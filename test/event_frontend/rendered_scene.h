// A rendered test scene: a textured far background seen by a rotating
// camera, with an optional textured rectangle moving on its own; frames are
// rendered finely in time and turned into events by the project's
// EventSynthesizer (ESIM-like threshold crossings), so the events have the
// structure of real ones (edges, texture, polarity, noise).
#pragma once

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "e2vins/common/camera_model.h"
#include "e2vins/event_frontend/event_synthesis.h"
#include "synthetic_events.h"

namespace e2vins {
namespace test {

inline cv::Mat randomTexture(int width, int height, unsigned seed) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat fine, coarse;
  cv::GaussianBlur(noise, fine, cv::Size(0, 0), 1.5);
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 5.0);
  cv::Mat tex = fine + 2.0 * coarse;
  cv::normalize(tex, tex, 0.05, 1.0, cv::NORM_MINMAX);
  return tex;
}

struct RenderedScene {
  std::vector<Event> events;
  std::vector<ImuSample> imu;
  cv::Mat mask;        // CV_8U, 255 where the moving rectangle is at t_end
  double t_end = 0.0;
};

struct RenderSpec {
  double t_end = 1.0;
  double duration = 0.05;     // rendered before t_end (the first frames warm up)
  double frame_dt = 2.5e-4;   // s between rendered frames
  Eigen::Vector3d body_rate = Eigen::Vector3d(0.4, -0.9, 0.3);  // rad/s
  bool moving_patch = true;
  cv::Rect patch = cv::Rect(140, 80, 60, 50);     // at t_end, compensated grid
  Eigen::Vector2d patch_velocity = Eigen::Vector2d(300, 120);  // px/s
  unsigned seed = 1;
};

inline RenderedScene renderScene(const CameraModel& cam, const Eigen::Matrix4d& body_T_cam,
                                 const RenderSpec& spec) {
  const int w = cam.width(), h = cam.height();
  const int margin = 80;
  const cv::Mat background = randomTexture(w + 2 * margin, h + 2 * margin, spec.seed);
  const cv::Mat patch_tex = randomTexture(spec.patch.width, spec.patch.height, spec.seed + 7);
  const Eigen::Matrix3d R_bc = body_T_cam.topLeftCorner<3, 3>();
  const Eigen::Vector3d w_c = R_bc.transpose() * spec.body_rate;

  std::vector<Eigen::Vector3d> rays(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) rays[y * w + x] = cam.lift(Eigen::Vector2d(x, y));

  EventSynthesisConfig synth;
  synth.seed = spec.seed;
  EventSynthesizer synthesizer(w, h, synth);
  RenderedScene scene;
  scene.t_end = spec.t_end;
  const int frames = static_cast<int>(std::lround(spec.duration / spec.frame_dt));
  cv::Mat image(h, w, CV_32F);
  std::string error;
  for (int f = 0; f <= frames; ++f) {
    const double t = spec.t_end - spec.duration + f * spec.frame_dt;
    const Eigen::Matrix3d R = expSO3(w_c * (t - spec.t_end));  // R(t_end <- t)
    const Eigen::Vector2d shift = spec.patch_velocity * (t - spec.t_end);
    for (int y = 0; y < h; ++y) {
      float* row = image.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        Eigen::Vector2d q;
        if (!cam.project(R * rays[y * w + x], &q)) {
          row[x] = 0.5f;
          continue;
        }
        const double px = q.x() - shift.x() - spec.patch.x, py = q.y() - shift.y() - spec.patch.y;
        if (spec.moving_patch && px >= 0 && py >= 0 && px < spec.patch.width - 1 &&
            py < spec.patch.height - 1) {
          row[x] = patch_tex.at<float>(static_cast<int>(py), static_cast<int>(px));
          continue;
        }
        const int bx = static_cast<int>(std::lround(q.x())) + margin;
        const int by = static_cast<int>(std::lround(q.y())) + margin;
        row[x] = (bx >= 0 && by >= 0 && bx < background.cols && by < background.rows)
                     ? background.at<float>(by, bx)
                     : 0.5f;
      }
    }
    std::vector<Event> events;
    synthesizer.addSample(EventSynthesizer::toLogIntensity(image, synth.log_eps), t, &events,
                          &error);
    scene.events.insert(scene.events.end(), events.begin(), events.end());
  }
  scene.mask = cv::Mat::zeros(h, w, CV_8U);
  if (spec.moving_patch) scene.mask(spec.patch & cv::Rect(0, 0, w, h)).setTo(255);
  SceneSpec gyro;
  gyro.t_end = spec.t_end;
  gyro.body_rate = spec.body_rate;
  scene.imu = gyroSamples(gyro, spec.t_end - spec.duration - 0.01, 200.0, Eigen::Vector3d::Zero());
  return scene;
}

}  // namespace test
}  // namespace e2vins
