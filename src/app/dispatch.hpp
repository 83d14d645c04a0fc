// Run-time names to compile-time types, over the registry tuples (methods, kernels).
#pragma once

#include <string>
#include <string_view>
#include <tuple>

namespace spsph {

/// Calls f(T{}) for the type T of the tuple whose T::name equals `name`; false when none matches.
template <class Tuple, class F>
bool dispatch_by_name(std::string_view name, F&& f) {
  return std::apply(
      [&](auto... candidates) {
        return ((decltype(candidates)::name == name ? (f(candidates), true) : false) || ...);
      },
      Tuple{});
}

/// "a, b, c" from the names of the tuple's types, for help texts and error messages.
template <class Tuple>
std::string registry_names(std::string_view separator = ", ") {
  std::string out;
  std::apply(
      [&](auto... entries) {
        ((out += (out.empty() ? "" : std::string(separator)) + std::string(decltype(entries)::name)), ...);
      },
      Tuple{});
  return out;
}

}  // namespace spsph
