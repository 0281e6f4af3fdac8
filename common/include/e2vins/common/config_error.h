// The one error type of configuration loading: what() is one line,
// "<file>: <key>: <what is wrong>".
#pragma once

#include <stdexcept>
#include <string>

namespace e2vins {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& reason);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_, key_;
};

}  // namespace e2vins
