// diagnostics.csv, run.json and atomic text files (see text_outputs.hpp).
#include "io/text_outputs.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "core/errors.hpp"

namespace spsph::io {
namespace {

/// %.17g: enough digits to read every double back exactly.
std::string exact_number(double value) {
  std::array<char, 32> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.17g", value);
  return buffer.data();
}

std::string integer_text(std::int64_t value) {
  std::array<char, 24> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%" PRId64, value);
  return buffer.data();
}

bool is_integer_column(const std::string& name) { return name == "step" || name == "particles"; }

std::string header_line(const std::vector<std::string>& columns) {
  std::string line;
  for (const auto& column : columns) line += (line.empty() ? "" : ",") + column;
  return line + "\n";
}

/// The step of a complete data row, if the row has `columns` fields and a whole-number step.
std::optional<std::int64_t> row_step(const std::string& row, std::size_t columns, std::size_t step_column) {
  std::vector<std::string_view> fields;
  std::string_view rest(row);
  while (true) {
    const auto comma = rest.find(',');
    fields.push_back(rest.substr(0, comma));
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (fields.size() != columns) return std::nullopt;
  const std::string_view step = fields[step_column];
  std::int64_t value = 0;
  const auto result = std::from_chars(step.data(), step.data() + step.size(), value);
  if (result.ec != std::errc() || result.ptr != step.data() + step.size()) return std::nullopt;
  return value;
}

/// The file's header and its leading complete rows with step <= keep_until_step (the rest was written
/// after the checkpoint being restarted from, or cut short by the interruption).
std::string kept_text(const std::string& path, const std::string& header, std::size_t columns,
                      std::size_t step_column, std::int64_t keep_until_step) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.empty()) return header;
  const auto header_end = text.find('\n');
  if (header_end == std::string::npos || text.substr(0, header_end + 1) != header) {
    throw InputError(path + ": the existing header '" + text.substr(0, std::min(header_end, text.size())) +
                     "' differs from this run's columns '" + header.substr(0, header.size() - 1) +
                     "'; restart with the settings of the interrupted run");
  }
  std::size_t kept_end = header_end + 1;
  while (kept_end < text.size()) {
    const auto row_end = text.find('\n', kept_end);
    if (row_end == std::string::npos) break;  // a row cut short
    const auto step = row_step(text.substr(kept_end, row_end - kept_end), columns, step_column);
    if (!step || *step > keep_until_step) break;
    kept_end = row_end + 1;
  }
  return text.substr(0, kept_end);
}

/// A value in JSON: a string with the escapes RFC 8259 requires.
std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          std::array<char, 8> escape{};
          std::snprintf(escape.data(), escape.size(), "\\u%04x",
                        static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += escape.data();
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

/// Re-indents compact JSON produced by JsonObject: objects and arrays open a level, and an empty one stays
/// on its line.
std::string pretty_json(const std::string& compact, int indent) {
  std::string out;
  int depth = 0;
  bool in_string = false;
  const auto new_line = [&out, &depth, indent] {
    out += '\n';
    out.append(static_cast<std::size_t>(depth * indent), ' ');
  };
  for (std::size_t k = 0; k < compact.size(); ++k) {
    const char c = compact[k];
    if (in_string) {
      out += c;
      if (c == '\\') {
        out += compact[++k];
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    switch (c) {
      case '"':
        in_string = true;
        out += c;
        break;
      case '{':
      case '[':
        out += c;
        if (compact[k + 1] == (c == '{' ? '}' : ']')) {
          out += compact[++k];
        } else {
          ++depth;
          new_line();
        }
        break;
      case '}':
      case ']':
        --depth;
        new_line();
        out += c;
        break;
      case ',':
        out += c;
        new_line();
        break;
      case ':':
        out += ": ";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

DiagnosticsWriter::DiagnosticsWriter(const std::string& path, std::vector<std::string> columns,
                                     std::int64_t keep_until_step, bool restart)
    : path_(path), columns_(std::move(columns)) {
  const std::string header = header_line(columns_);
  std::error_code error;
  if (restart && std::filesystem::exists(path_, error)) {
    const auto step = std::find(columns_.begin(), columns_.end(), "step");
    if (step == columns_.end())
      throw std::invalid_argument("DiagnosticsWriter: a restart needs a 'step' column");
    const auto step_column = static_cast<std::size_t>(step - columns_.begin());
    write_file_atomically(path_, kept_text(path_, header, columns_.size(), step_column, keep_until_step));
    out_.open(path_, std::ios::binary | std::ios::app);
  } else {
    out_.open(path_, std::ios::binary | std::ios::trunc);
    out_ << header;
  }
  if (!out_) throw OutputError(path_ + ": cannot open the diagnostics file for writing");
}

void DiagnosticsWriter::write_row(const std::vector<double>& values) {
  if (values.size() != columns_.size()) {
    throw std::invalid_argument("DiagnosticsWriter: " + std::to_string(values.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  }
  std::string row;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) row += ',';
    row += is_integer_column(columns_[k]) ? integer_text(static_cast<std::int64_t>(std::llround(values[k])))
                                          : exact_number(values[k]);
  }
  row += '\n';
  out_ << row;
  if (!out_) throw OutputError(path_ + ": cannot append to the diagnostics file");
}

void DiagnosticsWriter::flush() {
  out_.flush();
  if (!out_) throw OutputError(path_ + ": cannot write the diagnostics file");
}

JsonObject& JsonObject::add(const std::string& key, double value) {
  items_.emplace_back(key, std::isfinite(value) ? exact_number(value) : std::string("null"));
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, std::int64_t value) {
  items_.emplace_back(key, integer_text(value));
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, const std::string& value) {
  items_.emplace_back(key, json_string(value));
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, const JsonObject& value) {
  items_.emplace_back(key, value.str());
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, const JsonArray& value) {
  items_.emplace_back(key, value.str());
  return *this;
}

JsonArray& JsonArray::push(double value) {
  items_.push_back(std::isfinite(value) ? exact_number(value) : std::string("null"));
  return *this;
}

JsonArray& JsonArray::push(const std::string& value) {
  items_.push_back(json_string(value));
  return *this;
}

JsonArray& JsonArray::push(const JsonObject& value) {
  items_.push_back(value.str());
  return *this;
}

std::string JsonArray::str() const {
  std::string compact = "[";
  for (std::size_t k = 0; k < items_.size(); ++k) compact += (k > 0 ? "," : "") + items_[k];
  return compact + ']';
}

std::string JsonObject::str(int indent) const {
  std::string compact = "{";
  for (std::size_t k = 0; k < items_.size(); ++k) {
    if (k > 0) compact += ',';
    compact += json_string(items_[k].first) + ':' + items_[k].second;
  }
  compact += '}';
  return indent > 0 ? pretty_json(compact, indent) : compact;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) throw OutputError(path + ": cannot create " + temporary + ": " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const int write_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    const int cause = written ? errno : write_errno;
    std::remove(temporary.c_str());
    throw OutputError(path + ": cannot write " + temporary + ": " + std::strerror(cause));
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::remove(temporary.c_str());
    throw OutputError(path + ": cannot move " + temporary + " into place: " + error.message());
  }
}

std::int64_t peak_resident_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) != 0) continue;
    std::istringstream fields(line.substr(6));
    std::int64_t kilobytes = 0;
    if (fields >> kilobytes) return kilobytes * 1024;  // the kernel writes "VmHWM:   41544 kB"
  }
  return 0;
}

}  // namespace spsph::io
