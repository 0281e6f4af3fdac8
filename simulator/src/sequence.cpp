#include "e2vins/sim/sequence.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "e2vins/event_frontend/event_synthesis.h"

namespace e2vins {
namespace sim {

namespace {

// Noise stream of frame k of a camera. cam1's streams sit 500000 frames past
// cam0's: more than any sequence has (3600 s at 20 Hz), so no two streams of
// any seed coincide, and cam0's are those of the mono generator.
uint64_t frameNoiseSeed(uint64_t seed, long frame, int camera) {
  return seed * 1000003ull + static_cast<uint64_t>(frame) + 1 + static_cast<uint64_t>(camera) * 500000ull;
}

cv::Mat noisyBgr(const cv::Mat& intensity, uint64_t noise_seed) {
  cv::Mat noise(intensity.size(), CV_32FC1);
  cv::RNG rng(noise_seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, SequenceGenerator::kImageNoise);
  cv::Mat grey;
  cv::Mat(intensity + noise).convertTo(grey, CV_8U, 255.0, 0.5);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

std::optional<HandheldSettings> handheldSettings(const SimOptions& o) {
  if (o.profile != Profile::kHandheld) return std::nullopt;
  return drawHandheldSettings(o.seed, o.duration, o.handheld);
}

Trajectory makeTrajectory(const SimOptions& o, const Layout& layout, const std::optional<HandheldSettings>& h) {
  if (h) return Trajectory(h->walk, layout.body_nominal);
  return Trajectory(o.motion, layout.body_nominal, o.seed, scenarioStops(o.scenario, o.seed, o.duration));
}

}  // namespace

SequenceGenerator::SequenceGenerator(const SimOptions& options)
    : options_(options),
      layout_(makeLayout(options.layout)),
      camera_(std::make_shared<PinholeCamera>(layout_.camera)),
      handheld_(handheldSettings(options)),
      trajectory_(makeTrajectory(options, layout_, handheld_)),
      scene_(Scene::build(options.level, options.seed, options.duration, trajectory_, options.scenario)),
      renderer_(camera_, layout_.body_T_cam),
      substeps_(std::max(1, static_cast<int>(std::lround(options.event_sample_rate / layout_.frame_rate)))) {
  if (options_.stereo) right_renderer_.emplace(camera_, layout_.body_T_cam1);
}

SequenceStats SequenceGenerator::run(SequenceSink* sink, const std::function<void(double)>& progress) {
  SequenceStats stats;
  const int threads = std::max(1, options_.threads);
  const double sample_rate = substeps_ * layout_.frame_rate;  // event samples per second
  const bool rolling = handheld_ && handheld_->readout > 0.0;
  const double line_delay = rolling ? handheld_->readout / layout_.camera.height : 0.0;

  // The car's frames sit on every substeps-th event sample and its IMU on a
  // regular grid; the handheld's come from its clock.
  std::vector<FrameTime> frames;
  std::vector<double> imu_times;
  long total_samples = 0;
  if (handheld_) {
    frames = frameTimes(handheld_->clock, layout_.frame_rate, options_.duration, 0.5 * handheld_->readout);
    imu_times = imuTimes(handheld_->clock, options_.imu.rate, options_.duration);
    total_samples = static_cast<long>(std::floor(options_.duration * sample_rate + 1e-9)) + 1;
  } else {
    const double frame_dt = 1.0 / layout_.frame_rate;
    const int count = static_cast<int>(std::floor(options_.duration / frame_dt + 1e-9)) + 1;
    for (int k = 0; k < count; ++k) {
      FrameTime f;
      f.index = k;
      f.t = f.stamp = static_cast<double>(static_cast<long>(k) * substeps_) / sample_rate;
      frames.push_back(f);
    }
    const double imu_dt = 1.0 / options_.imu.rate;
    const long imu_count = static_cast<long>(std::floor(options_.duration / imu_dt + 1e-9)) + 1;
    for (long i = 0; i < imu_count; ++i) imu_times.push_back(i * imu_dt);
    total_samples = static_cast<long>(count - 1) * substeps_ + 1;
  }

  ImuSynthesizer imu(options_.imu, options_.seed, options_.imu_noise_free);
  size_t imu_next = 0;
  Eigen::Vector3d last_p = trajectory_.at(0.0).p;
  stats.imu_dt_min = std::numeric_limits<double>::infinity();
  auto emitImuUpTo = [&](double t) {
    for (; imu_next < imu_times.size() && imu_times[imu_next] <= t + 1e-12; ++imu_next) {
      const BodyState truth = trajectory_.at(imu_times[imu_next]);
      const Eigen::Vector3d ba = imu.accBias(), bg = imu.gyrBias();
      const double dt = imu_next ? imu_times[imu_next] - imu_times[imu_next - 1] : 1.0 / options_.imu.rate;
      const ImuSample sample = handheld_ ? imu.measure(truth, dt) : imu.measure(truth);
      sink->onImu(sample, truth, ba, bg);
      stats.path_length += (truth.p - last_p).norm();
      last_p = truth.p;
      ++stats.imu_samples;
      if (imu_next) {
        stats.imu_dt_min = std::min(stats.imu_dt_min, dt);
        stats.imu_dt_max = std::max(stats.imu_dt_max, dt);
      }
      stats.max_angular_rate = std::max(stats.max_angular_rate, truth.omega.norm());
    }
  };

  std::unique_ptr<EventSynthesizer> synthesizer;
  if (options_.events) {
    synthesizer = std::make_unique<EventSynthesizer>(camera_->width(), camera_->height(), options_.events_config);
  }
  std::vector<Event> pending;
  long packet_index = 0;  // packet k covers (k L, (k+1) L]
  double events_done = 0.0;  // every event up to this time is pending or handed on
  auto flushPackets = [&](double t_done, bool final) {
    while (true) {
      const double end = (packet_index + 1) * kPacketLength;
      if (end > t_done + 1e-12 && !(final && !pending.empty())) break;
      if (end > options_.duration + kPacketLength) break;
      auto split = std::upper_bound(pending.begin(), pending.end(), end,
                                    [](double t, const Event& e) { return t < e.t; });
      std::vector<Event> packet(pending.begin(), split);
      pending.erase(pending.begin(), split);
      sink->onEvents(end, packet);
      ++stats.packets;
      ++packet_index;
    }
  };

  // A handheld frame: rolling shutter, averaged over its exposure (motion
  // blur; object ids and depth from the middle of it) and scaled by the
  // auto-exposure gain.
  auto renderFrame = [&](const Renderer& renderer, double t, RenderOutput* out) {
    const std::vector<double> exposure_offsets =
        handheld_ ? handheld_->exposure.sampleOffsets(
                        blurPixels(trajectory_.at(t), handheld_->exposure.time, layout_.camera.fx))
                  : std::vector<double>{0.0};
    auto once = [&](double t_render, RenderOutput* o) {
      if (rolling) {
        renderer.renderRollingShutter(scene_, trajectory_, t_render, line_delay, o, threads);
      } else {
        renderer.render(scene_, trajectory_.at(t_render), o, threads);
      }
    };
    if (exposure_offsets.size() == 1) {
      once(t, out);
    } else {
      cv::Mat sum = cv::Mat::zeros(camera_->height(), camera_->width(), CV_32FC1);
      RenderOutput part;
      for (size_t j = 0; j < exposure_offsets.size(); ++j) {
        RenderOutput* target = j == exposure_offsets.size() / 2 ? out : &part;
        once(t + exposure_offsets[j], target);
        sum += target->intensity;
      }
      out->intensity = sum / static_cast<double>(exposure_offsets.size());
    }
    if (handheld_) out->intensity *= handheld_->exposure.gain(t);
  };

  double mask_sum = 0.0;
  auto deliverFrame = [&](const FrameTime& f, const RenderOutput& rendered) {
    const cv::Mat bgr = noisyBgr(rendered.intensity, frameNoiseSeed(options_.seed, f.index, 0));
    const cv::Mat mask = Renderer::movingMask(scene_, rendered, f.t);
    const double fraction = cv::countNonZero(mask) / static_cast<double>(mask.total());
    mask_sum += fraction;
    stats.max_mask_fraction = std::max(stats.max_mask_fraction, fraction);
    ++stats.frames;
    if (synthesizer) flushPackets(events_done, false);
    sink->onTimedFrame(f, bgr, mask, rendered);
    if (right_renderer_) {
      RenderOutput right;
      renderFrame(*right_renderer_, f.t, &right);
      sink->onTimedRightFrame(f, noisyBgr(right.intensity, frameNoiseSeed(options_.seed, f.index, 1)), right);
    }
  };

  // Event samples and frames merged in time order; a car frame (at an event
  // sample's instant) reuses its render.
  RenderOutput rendered, frame_render;
  double next_progress = 1.0;
  auto tick = [&](double t) {
    if (progress && t >= next_progress) {
      progress(t);
      next_progress += 1.0;
    }
  };
  const double never = std::numeric_limits<double>::infinity();
  long s = 0;
  size_t k = 0;
  while (s < total_samples || k < frames.size()) {
    if (k < frames.size() && frames[k].dropped) {
      ++stats.frames_dropped;
      ++k;
      continue;
    }
    const double t_sample = s < total_samples ? static_cast<double>(s) / sample_rate : never;
    const double t_frame = k < frames.size() ? frames[k].t : never;
    if (t_sample <= t_frame) {
      const bool frame_here = t_sample == t_frame && !handheld_;
      if (!frame_here && !synthesizer) {
        ++s;
        continue;
      }
      emitImuUpTo(t_sample);
      renderer_.render(scene_, trajectory_.at(t_sample), &rendered, threads);
      if (synthesizer) {
        const cv::Mat log_image =
            EventSynthesizer::toLogIntensity(rendered.intensity, options_.events_config.log_eps);
        std::vector<Event> fresh;
        std::string error;
        synthesizer->addSample(log_image, t_sample, &fresh, &error, threads);
        for (const Event& e : fresh) stats.on_events += e.polarity ? 1 : 0;
        stats.events += fresh.size();
        pending.insert(pending.end(), fresh.begin(), fresh.end());
        ++stats.event_samples;
        events_done = t_sample;
      }
      if (frame_here) {
        deliverFrame(frames[k++], rendered);
      } else {
        flushPackets(events_done, false);
      }
      tick(t_sample);
      ++s;
    } else {
      emitImuUpTo(t_frame);
      renderFrame(renderer_, t_frame, &frame_render);
      deliverFrame(frames[k++], frame_render);
      tick(t_frame);
    }
  }
  emitImuUpTo(options_.duration);
  if (synthesizer) flushPackets(options_.duration, true);
  stats.mean_mask_fraction = stats.frames ? mask_sum / stats.frames : 0.0;
  if (stats.imu_samples < 2) stats.imu_dt_min = 0.0;
  return stats;
}

}  // namespace sim
}  // namespace e2vins
