#include "e2vins/sim/sequence.h"

#include <algorithm>
#include <cmath>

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

}  // namespace

SequenceGenerator::SequenceGenerator(const SimOptions& options)
    : options_(options),
      layout_(makeLayout(options.layout)),
      camera_(std::make_shared<PinholeCamera>(layout_.camera)),
      trajectory_(options.motion, layout_.body_nominal, options.seed,
                  scenarioWarp(options.scenario, options.seed, options.duration)),
      scene_(Scene::build(options.level, options.seed, options.duration, trajectory_, options.scenario)),
      renderer_(camera_, layout_.body_T_cam),
      substeps_(std::max(1, static_cast<int>(std::lround(options.event_sample_rate / layout_.frame_rate)))) {
  if (options_.stereo) right_renderer_.emplace(camera_, layout_.body_T_cam1);
}

SequenceStats SequenceGenerator::run(SequenceSink* sink, const std::function<void(double)>& progress) {
  SequenceStats stats;
  const double frame_dt = 1.0 / layout_.frame_rate;
  const int frames = static_cast<int>(std::floor(options_.duration / frame_dt + 1e-9)) + 1;
  const double imu_dt = 1.0 / options_.imu.rate;
  const long imu_count = static_cast<long>(std::floor(options_.duration / imu_dt + 1e-9)) + 1;
  const int threads = std::max(1, options_.threads);

  ImuSynthesizer imu(options_.imu, options_.seed, options_.imu_noise_free);
  long imu_next = 0;
  Eigen::Vector3d last_p = trajectory_.at(0.0).p;
  auto emitImuUpTo = [&](double t) {
    for (; imu_next < imu_count && imu_next * imu_dt <= t + 1e-12; ++imu_next) {
      const BodyState truth = trajectory_.at(imu_next * imu_dt);
      const Eigen::Vector3d ba = imu.accBias(), bg = imu.gyrBias();
      const ImuSample sample = imu.measure(truth);
      sink->onImu(sample, truth, ba, bg);
      stats.path_length += (truth.p - last_p).norm();
      last_p = truth.p;
      ++stats.imu_samples;
    }
  };

  std::unique_ptr<EventSynthesizer> synthesizer;
  if (options_.events) {
    synthesizer = std::make_unique<EventSynthesizer>(camera_->width(), camera_->height(), options_.events_config);
  }
  std::vector<Event> pending;
  long packet_index = 0;  // packet k covers (k L, (k+1) L]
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

  RenderOutput rendered;
  double mask_sum = 0.0;
  double next_progress = 1.0;
  const long total_samples = static_cast<long>(frames - 1) * substeps_ + 1;
  for (long s = 0; s < total_samples; ++s) {
    const bool is_frame = s % substeps_ == 0;
    if (!is_frame && !synthesizer) continue;
    const double t = static_cast<double>(s) / (substeps_ * layout_.frame_rate);
    emitImuUpTo(t);
    renderer_.render(scene_, trajectory_.at(t), &rendered, threads);

    if (synthesizer) {
      const cv::Mat log_image = EventSynthesizer::toLogIntensity(rendered.intensity, options_.events_config.log_eps);
      std::vector<Event> fresh;
      std::string error;
      synthesizer->addSample(log_image, t, &fresh, &error, threads);
      for (const Event& e : fresh) stats.on_events += e.polarity ? 1 : 0;
      stats.events += fresh.size();
      pending.insert(pending.end(), fresh.begin(), fresh.end());
      ++stats.event_samples;
    }

    if (is_frame) {
      const long k = s / substeps_;
      const cv::Mat bgr = noisyBgr(rendered.intensity, frameNoiseSeed(options_.seed, k, 0));
      const cv::Mat mask = Renderer::movingMask(scene_, rendered, t);
      const double fraction = cv::countNonZero(mask) / static_cast<double>(mask.total());
      mask_sum += fraction;
      stats.max_mask_fraction = std::max(stats.max_mask_fraction, fraction);
      ++stats.frames;
      if (synthesizer) flushPackets(t, false);
      sink->onFrame(t, bgr, mask, rendered);
      if (right_renderer_) {
        RenderOutput right;
        right_renderer_->render(scene_, trajectory_.at(t), &right, threads);
        sink->onRightFrame(t, noisyBgr(right.intensity, frameNoiseSeed(options_.seed, k, 1)), right);
      }
    } else if (synthesizer) {
      flushPackets(t, false);
    }
    if (progress && t >= next_progress) {
      progress(t);
      next_progress += 1.0;
    }
  }
  emitImuUpTo(options_.duration);
  if (synthesizer) flushPackets(options_.duration, true);
  stats.mean_mask_fraction = stats.frames ? mask_sum / stats.frames : 0.0;
  return stats;
}

}  // namespace sim
}  // namespace e2vins
