#include "runtime/math_function.h"

namespace shiftlaw {

namespace {
constexpr const char* kNames[kNumMathFunctions] = {"sin", "cos", "tanh"};
} // namespace

const char* functionName(MathFunction f) {
  return kNames[static_cast<size_t>(f)];
}

std::optional<MathFunction> functionByName(std::string_view name) {
  for (int i = 0; i < kNumMathFunctions; ++i)
    if (name == kNames[i]) return static_cast<MathFunction>(i);
  return std::nullopt;
}

std::string functionNameList() {
  std::string list;
  for (int i = 0; i < kNumMathFunctions; ++i)
    list += std::string(i == 0 ? "" : i + 1 == kNumMathFunctions ? " and " : ", ") + kNames[i];
  return list;
}

} // namespace shiftlaw
