// The command-line spelling of a parameter name: end_time -> end-time.
#pragma once

#include <string>
#include <string_view>

namespace spsph {

inline std::string option_name(std::string_view parameter) {
  std::string name(parameter);
  for (char& c : name) {
    if (c == '_') c = '-';
  }
  return name;
}

}  // namespace spsph
