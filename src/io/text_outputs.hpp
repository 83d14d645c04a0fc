// diagnostics.csv and run.json.
#pragma once

#include <concepts>
#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace spsph::io {

/// Appends one row per step to `<dir>/diagnostics.csv`. On restart, rows after `keep_until_step`
/// are dropped first so that the file continues exactly as an uninterrupted run would have written it.
class DiagnosticsWriter {
 public:
  DiagnosticsWriter(const std::string& path, std::vector<std::string> columns, std::int64_t keep_until_step,
                    bool restart);
  void write_row(
      const std::vector<double>& values);  // values in column order; step column written as integer
  void flush();

 private:
  std::string path_;
  std::vector<std::string> columns_;
  std::ofstream out_;
};

class JsonArray;

/// A JSON object built in order; values are numbers, booleans, strings, nested objects or arrays.
class JsonObject {
 public:
  JsonObject& add(const std::string& key, double value);
  JsonObject& add(const std::string& key, std::int64_t value);
  JsonObject& add(const std::string& key, const std::string& value);
  JsonObject& add(const std::string& key, const JsonObject& value);
  JsonObject& add(const std::string& key, const JsonArray& value);
  /// A boolean (a template, so that a string literal never converts to it).
  template <class Bool>
  requires std::same_as<Bool, bool> JsonObject& add(const std::string& key, Bool value) {
    items_.emplace_back(key, value ? "true" : "false");
    return *this;
  }
  [[nodiscard]] std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> items_;  // key, encoded value
};

/// A JSON array built in order, of the values JsonObject takes.
class JsonArray {
 public:
  JsonArray& push(double value);
  JsonArray& push(const std::string& value);
  JsonArray& push(const JsonObject& value);
  [[nodiscard]] std::string str() const;

 private:
  std::vector<std::string> items_;  // encoded values
};

/// Writes text to `path` atomically (temporary file in the same folder, then rename).
void write_file_atomically(const std::string& path, const std::string& text);

/// The process's peak resident set in bytes: VmHWM of /proc/self/status (Linux), which starts afresh at
/// exec, unlike getrusage's ru_maxrss, which keeps the resident set of the process that was exec'ed (a
/// large Python parent's, copied at fork). 0 where it cannot be read.
std::int64_t peak_resident_bytes();

}  // namespace spsph::io
