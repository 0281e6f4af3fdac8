#include "e2vins/event_frontend/event_text_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace e2vins {
namespace {

const char* skipSpace(const char* p) {
  while (*p == ' ' || *p == '\t' || *p == '\r' || *p == ',') ++p;
  return p;
}

// Parses a non-negative integer pixel coordinate that fits uint16.
bool parseCoordinate(const char** p, uint16_t* value) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(*p, &end);
  if (end == *p || errno == ERANGE) return false;
  if (!(v >= 0.0) || v > 65535.0 || v != std::floor(v)) return false;
  *value = static_cast<uint16_t>(v);
  *p = end;
  return true;
}

}  // namespace

int parseEventTextLine(const char* line, Event* event, std::string* reason) {
  const char* p = skipSpace(line);
  if (*p == '\0' || *p == '\n' || *p == '#') return 0;
  char* end = nullptr;
  const double t = std::strtod(p, &end);
  if (end == p) {
    *reason = "timestamp is not a number";
    return -1;
  }
  if (!std::isfinite(t)) {
    *reason = "timestamp is not finite";
    return -1;
  }
  p = skipSpace(end);
  uint16_t x = 0, y = 0;
  if (!parseCoordinate(&p, &x)) {
    *reason = "x is not a pixel index in [0, 65535]";
    return -1;
  }
  p = skipSpace(p);
  if (!parseCoordinate(&p, &y)) {
    *reason = "y is not a pixel index in [0, 65535]";
    return -1;
  }
  p = skipSpace(p);
  const long pol = std::strtol(p, &end, 10);
  if (end == p || (pol != 0 && pol != 1 && pol != -1)) {
    *reason = "polarity is not 0, 1 or -1";
    return -1;
  }
  p = skipSpace(end);
  if (*p != '\0' && *p != '\n') {
    *reason = "extra fields after 't x y p'";
    return -1;
  }
  event->t = t;
  event->x = x;
  event->y = y;
  event->polarity = pol > 0;
  return 1;
}

bool EventTextReader::open(const std::string& path, std::string* error) {
  path_ = path;
  stats_ = EventTextStats();
  in_.close();
  in_.clear();
  in_.open(path);
  if (!in_) {
    if (error) *error = path + ": cannot open event file";
    return false;
  }
  return true;
}

bool EventTextReader::readBatch(size_t max_events, std::vector<Event>* out) {
  size_t added = 0;
  Event event;
  std::string reason;
  while (added < max_events && std::getline(in_, line_)) {
    ++stats_.lines;
    const int kind = parseEventTextLine(line_.c_str(), &event, &reason);
    if (kind == 1) {
      out->push_back(event);
      ++added;
      ++stats_.events;
    } else if (kind == 0) {
      ++stats_.comment_lines;
    } else {
      if (stats_.bad_lines == 0)
        stats_.first_error = path_ + ":" + std::to_string(stats_.lines) + ": " + reason;
      ++stats_.bad_lines;
    }
  }
  return added > 0;
}

bool readEventTextFile(const std::string& path, std::vector<Event>* events, EventTextStats* stats,
                       std::string* error) {
  EventTextReader reader;
  if (!reader.open(path, error)) return false;
  while (reader.readBatch(1 << 20, events)) {
  }
  if (stats) *stats = reader.stats();
  return true;
}

}  // namespace e2vins
