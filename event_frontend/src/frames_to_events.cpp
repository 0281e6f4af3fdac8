#include "e2vins/event_frontend/frames_to_events.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace e2vins {
namespace {

// 8-bit grey of an accepted frame (its log intensity was already checked).
cv::Mat greyOf(const cv::Mat& frame) {
  cv::Mat grey = frame;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  if (grey.depth() == CV_8U) return grey.clone();
  cv::Mat out;
  grey.convertTo(out, CV_8U, grey.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
  return out;
}

// The synthesizer's order: time, then row, column, polarity (a functor, so
// that the sort inlines it).
struct EventBefore {
  bool operator()(const Event& a, const Event& b) const {
    if (a.t != b.t) return a.t < b.t;
    if (a.y != b.y) return a.y < b.y;
    if (a.x != b.x) return a.x < b.x;
    return a.polarity < b.polarity;
  }
};

// Sorts the events of (t0, t1] from events[begin, end): the tiles' runs
// interleave uniformly in time, so a bucket pass by time leaves a few
// events per bucket to order (linear time, where merging 100 runs is not).
void sortByTime(std::vector<Event>* events, size_t begin, double t0, double t1, std::vector<Event>* scratch) {
  const size_t n = events->size() - begin;
  if (n < 2) return;
  const size_t buckets = std::max<size_t>(1, n / 4);
  const double scale = buckets / std::max(t1 - t0, 1e-12);
  auto bucketOf = [&](const Event& e) {
    return std::min(buckets - 1, static_cast<size_t>(std::max(0.0, (e.t - t0) * scale)));
  };
  std::vector<size_t> start(buckets + 1, 0);
  for (size_t k = begin; k < events->size(); ++k) ++start[bucketOf((*events)[k]) + 1];
  for (size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  scratch->resize(n);
  std::vector<size_t> fill(start.begin(), start.end() - 1);
  for (size_t k = begin; k < events->size(); ++k) (*scratch)[fill[bucketOf((*events)[k])]++] = (*events)[k];
  for (size_t b = 0; b < buckets; ++b) std::sort(scratch->begin() + start[b], scratch->begin() + start[b + 1], EventBefore());
  std::copy(scratch->begin(), scratch->end(), events->begin() + begin);
}

}  // namespace

FramesToEvents::FramesToEvents(int width, int height, const EventSynthesisConfig& config, int substeps,
                               bool adaptive, FrameInterpolation interpolation)
    : width_(width), height_(height), config_(config), substeps_(substeps), adaptive_(adaptive),
      interpolation_(interpolation) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    throw std::invalid_argument("frames to events: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is out of range");
  }
  if (substeps < 1 || substeps > kMaxSubsteps) {
    throw std::invalid_argument("frames to events: substeps must be in [1, " + std::to_string(kMaxSubsteps) +
                                "], got " + std::to_string(substeps));
  }
  tiles_per_row_ = (width + kTileSize - 1) / kTileSize;
  for (int y = 0; y < height; y += kTileSize) {
    for (int x = 0; x < width; x += kTileSize) {
      EventSynthesisConfig tile_config = config;
      // Own noise and threshold draws per tile (the synthesizer mixes the seed).
      tile_config.seed = config.seed + 0x9E3779B9u * static_cast<unsigned>(tiles_.size());
      const cv::Rect region(x, y, std::min(kTileSize, width - x), std::min(kTileSize, height - y));
      tiles_.push_back(Tile{region, EventSynthesizer(region.width, region.height, tile_config)});
    }
  }
  // The smallest per-pixel threshold bounds how far one sub-sample may move.
  float min_threshold = 1e9f;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) min_threshold = std::min({min_threshold, thresholdOn(x, y), thresholdOff(x, y)});
  }
  // Spread tails would otherwise force the cap on every interval.
  min_threshold_ = std::max(min_threshold, static_cast<float>(0.5 * std::min(config.threshold_pos, config.threshold_neg)));
}

const FramesToEvents::Tile& FramesToEvents::tileAt(int x, int y) const {
  return tiles_[static_cast<size_t>(y / kTileSize) * tiles_per_row_ + x / kTileSize];
}

float FramesToEvents::thresholdOn(int x, int y) const {
  const Tile& tile = tileAt(x, y);
  return tile.synthesizer.thresholdOn(x - tile.region.x, y - tile.region.y);
}

float FramesToEvents::thresholdOff(int x, int y) const {
  const Tile& tile = tileAt(x, y);
  return tile.synthesizer.thresholdOff(x - tile.region.x, y - tile.region.y);
}

void FramesToEvents::setFlowStep(double pixels) {
  if (!(pixels > 0.0) || !std::isfinite(pixels)) {
    throw std::invalid_argument("frames to events: flow step must be > 0 px, got " + std::to_string(pixels));
  }
  flow_step_ = pixels;
}

bool FramesToEvents::frameToLogIntensity(const cv::Mat& frame, double log_eps, cv::Mat* log_intensity,
                                         std::string* error) {
  const int type = frame.type();
  if (type == CV_8UC1 || type == CV_8UC3 || type == CV_32FC1) {
    *log_intensity = EventSynthesizer::toLogIntensity(frame, log_eps);
    return true;
  }
  if (type == CV_16UC1) {
    cv::Mat unit;
    frame.convertTo(unit, CV_32F, 1.0 / 65535.0);
    *log_intensity = EventSynthesizer::toLogIntensity(unit, log_eps);
    return true;
  }
  if (error) {
    *error = "frames to events: unsupported frame type " + std::to_string(type) + " with " +
             std::to_string(frame.channels()) + " channels (want 8-bit grey/BGR, 16-bit grey or float grey)";
  }
  return false;
}

int FramesToEvents::substepsFor(const Tile& tile, const cv::Mat& next) const {
  if (!adaptive_) return substeps_;
  if (interpolation_ == FrameInterpolation::kFlow) {
    // Along the flow the change is a moving edge: a sub-sample per flow step
    // of the motion of nearly all of the tile's pixels (the largest few are
    // often flow outliers).
    const double length = flow_.flowQuantile(kFlowQuantile, tile.region);
    return std::clamp(static_cast<int>(std::ceil(length / flow_step_)), substeps_, kMaxSubsteps);
  }
  const double max_change = cv::norm(next(tile.region), prev_(tile.region), cv::NORM_INF);
  if (!std::isfinite(max_change)) return kMaxSubsteps;
  const int needed = static_cast<int>(std::ceil(max_change / min_threshold_));
  return std::clamp(needed, substeps_, kMaxSubsteps);
}

bool FramesToEvents::convertTile(Tile* tile, const cv::Mat& next, double t, std::vector<Event>* events,
                                 std::string* error) {
  const int n = substepsFor(*tile, next);
  const cv::Rect& r = tile->region;
  tile_events_.clear();
  cv::Mat blend;
  for (int k = 1; k <= n; ++k) {
    const double a = static_cast<double>(k) / n;
    // The last sub-sample is the frame itself, at exactly its time.
    if (k == n) {
      blend = next(r);
    } else if (interpolation_ == FrameInterpolation::kFlow) {
      flow_.at(a, r, &blend);
    } else {
      cv::addWeighted(prev_(r), 1.0 - a, next(r), a, 0.0, blend);
    }
    const double tk = k == n ? t : t_prev_ + a * (t - t_prev_);
    // Sub-sample times only grow, and the size and type match: cannot fail.
    if (!tile->synthesizer.addSample(blend, tk, &tile_events_, error)) return false;
  }
  for (Event& e : tile_events_) {
    e.x = static_cast<uint16_t>(e.x + r.x);
    e.y = static_cast<uint16_t>(e.y + r.y);
  }
  events->insert(events->end(), tile_events_.begin(), tile_events_.end());
  last_substeps_ = std::max(last_substeps_, n);
  last_mean_substeps_ += static_cast<double>(n) * r.area() / (static_cast<double>(width_) * height_);
  return true;
}

bool FramesToEvents::addFrame(const cv::Mat& frame, double t, std::vector<Event>* events, std::string* error) {
  if (frame.cols != width() || frame.rows != height()) {
    if (error) {
      *error = "frames to events: frame is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
               ", expected " + std::to_string(width()) + "x" + std::to_string(height());
    }
    return false;
  }
  if (!std::isfinite(t) || (initialized() && !(t > t_prev_))) {
    if (error) {
      *error = "frames to events: frame time " + std::to_string(t) + " is not after the previous frame's (" +
               std::to_string(t_prev_) + ")";
    }
    return false;
  }
  cv::Mat next;
  if (!frameToLogIntensity(frame, config_.log_eps, &next, error)) return false;

  const bool use_flow = interpolation_ == FrameInterpolation::kFlow;
  cv::Mat grey = use_flow ? greyOf(frame) : cv::Mat();
  if (initialized()) {
    if (use_flow) flow_.setInterval(prev_grey_, prev_, grey, next);
    last_substeps_ = 0;
    last_mean_substeps_ = 0.0;
    const size_t begin = events->size();
    for (Tile& tile : tiles_) {
      if (!convertTile(&tile, next, t, events, error)) return false;
    }
    sortByTime(events, begin, t_prev_, t, &tile_events_);
  } else {
    // The first sample only sets the references: no events.
    for (Tile& tile : tiles_) {
      if (!tile.synthesizer.addSample(next(tile.region), t, events, error)) return false;
    }
    initialized_ = true;
  }
  prev_ = next;
  prev_grey_ = grey;
  t_prev_ = t;
  return true;
}

std::vector<EventChunk> splitIntoPackets(const std::vector<Event>& events, double t0, double t1,
                                         double packet_length) {
  std::vector<EventChunk> chunks;
  if (!(t1 > t0) || !(packet_length > 0.0)) {
    if (!events.empty()) chunks.push_back(EventChunk{events.back().t, events});
    return chunks;
  }
  // Slack for stamps near 1.6e9 s (0.24 us resolution): 0.05 s / 0.01 s gives 5 chunks, not 6.
  const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / packet_length - 1e-3)));
  chunks.resize(n);
  auto begin = events.begin();
  for (int k = 0; k < n; ++k) {
    const double end = k + 1 == n ? t1 : t0 + (t1 - t0) * (k + 1) / n;
    auto split = k + 1 == n ? events.end()
                            : std::upper_bound(begin, events.end(), end,
                                               [](double t, const Event& e) { return t < e.t; });
    chunks[k].events.assign(begin, split);
    chunks[k].stamp = chunks[k].events.empty() ? end : chunks[k].events.back().t;
    begin = split;
  }
  return chunks;
}

}  // namespace e2vins
