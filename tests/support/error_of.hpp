#pragma once

#include <exception>
#include <functional>
#include <string>

namespace tb::testing {

// The message of what `f` throws; empty when it does not throw.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace tb::testing
