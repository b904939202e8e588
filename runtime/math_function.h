// The elementary functions a law may apply: sin, cos and tanh (radians). Their names and
// their evaluation live here, once, for every layer: the front end's parser, law_impl.json's
// reader, the float controller, verify's exact reference and the SINDy libraries.
// compiler/law/functions.h adds what only the compiler needs (correctly rounded table entries
// and the error analysis's constants); math_function_mpfr.h the MPFR evaluation.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shiftlaw {

enum class MathFunction : uint8_t { Sin, Cos, Tanh };
inline constexpr int kNumMathFunctions = 3;

/// "sin", "cos", "tanh".
const char* functionName(MathFunction f);
/// The function a name denotes, if any.
std::optional<MathFunction> functionByName(std::string_view name);
/// The names, for messages: "sin, cos and tanh".
std::string functionNameList();

/// f(x) in the precision of T (std::sin, std::cos, std::tanh for double and long double).
template <typename T> T evaluateFunction(MathFunction f, T x) {
  switch (f) {
  case MathFunction::Sin:
    return std::sin(x);
  case MathFunction::Cos:
    return std::cos(x);
  case MathFunction::Tanh:
    return std::tanh(x);
  }
  return x;
}

} // namespace shiftlaw
