// Reader for event text files in the Event Camera Dataset format: one event
// per line, "t x y p" (t in seconds, x/y integer pixels, p 0/1 or -1/+1),
// '#' comment lines and blank lines skipped. Malformed lines are counted and
// skipped, never fatal; the first one is reported as "file:line: reason".
#pragma once

#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

#include "e2vins/common/types.h"

namespace e2vins {

struct EventTextStats {
  size_t lines = 0;          // lines read so far, including comments
  size_t events = 0;         // well-formed event lines
  size_t comment_lines = 0;  // '#' or blank
  size_t bad_lines = 0;      // malformed, skipped
  std::string first_error;   // "file:line: reason" of the first bad line, empty if none
};

// Streams a (possibly huge) event file in batches.
class EventTextReader {
 public:
  // Returns false with a one-line *error when the file cannot be opened.
  bool open(const std::string& path, std::string* error);

  // Appends up to max_events events to *out. Returns false once the file is
  // exhausted and nothing was appended.
  bool readBatch(size_t max_events, std::vector<Event>* out);

  const EventTextStats& stats() const { return stats_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  EventTextStats stats_;
};

// Parses one line. Returns 1 for an event, 0 for a comment/blank line and -1
// for a malformed line (with *reason).
int parseEventTextLine(const char* line, Event* event, std::string* reason);

// Reads a whole file. Returns false only if it cannot be opened.
bool readEventTextFile(const std::string& path, std::vector<Event>* events, EventTextStats* stats,
                       std::string* error);

}  // namespace e2vins
