// The design's C model, compiled natively (cc -O2) and loaded with dlopen: the fast bit-exact
// engine for closed loop (`eval --engine native`). verify proves the C model equal to the tape
// interpreter bit for bit, so both engines give identical episodes; the tape needs no compiler.
#pragma once

#include "runtime/tape.h"
#include "sim/controllers.h"
#include "support/shared_object.h"

#include <memory>
#include <string>
#include <vector>

namespace shiftlaw::sim {

class NativeLibrary {
public:
  /// Compiles (or reuses, cached under DIR/.native/<hash>/) DIR/<top>.c. Throws UserError.
  static std::shared_ptr<NativeLibrary> load(const std::string& dir);
  using EvalFn = void (*)(const int64_t*, int64_t*);
  EvalFn eval() const { return eval_; }

private:
  std::shared_ptr<SharedObject> object_;
  EvalFn eval_ = nullptr;
};

class NativeLaw {
public:
  NativeLaw(std::shared_ptr<NativeLibrary> lib, runtime::Tape tape);
  void act(const float* obs, double* action);
  int clampedInputs(const float* obs) const { return inputsOutside(tape_.inputs, obs); }

private:
  std::shared_ptr<NativeLibrary> lib_;
  runtime::Tape tape_;
  std::vector<int64_t> in_, out_;
};

} // namespace shiftlaw::sim
