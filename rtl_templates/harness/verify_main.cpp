// The verify front end of the harness: streams a file of vectors through the design with a
// bubble every seventh cycle, runs the C model on the same vectors, and writes both results
// for sim/verify/verify.cpp to compare with the tape interpreter.
//
//   harness VECTORS RESULTS
//   VECTORS: n (uint64), then n * kInputs int64 port values
//   RESULTS: n * kOutputs RTL outputs, then n * kOutputs C model outputs (int64)
// Exit status 0; 1 with a "FAIL ..." line when the RTL's timing is wrong; 2 on bad files.
#include "harness.h"

#include <cstdio>

extern "C" {
#include SL_C_HEADER
}

int main(int argc, char** argv) {
  using harness::kInputs, harness::kOutputs;
  if (argc != 3) return 2;
  FILE* in = std::fopen(argv[1], "rb");
  if (!in) return 2;
  uint64_t n = 0;
  if (std::fread(&n, 8, 1, in) != 1) return 2;
  std::vector<int64_t> vectors(n * kInputs);
  if (!vectors.empty() && std::fread(vectors.data(), 8, vectors.size(), in) != vectors.size())
    return 2;
  std::fclose(in);

  std::vector<int64_t> results(2 * n * kOutputs);
  uint64_t cycles = 0;
  {
    harness::Design design;
    std::string failure = design.stream(vectors.data(), results.data(), n, true, &cycles);
    if (!failure.empty()) {
      std::printf("FAIL %s\n", failure.c_str());
      return 1;
    }
  }
  int64_t* model = results.data() + n * kOutputs;
  for (uint64_t i = 0; i < n; ++i)
    SL_C_EVAL(vectors.data() + i * kInputs, model + i * kOutputs);

  FILE* o = std::fopen(argv[2], "wb");
  if (!o || std::fwrite(results.data(), 8, results.size(), o) != results.size()) return 2;
  std::fclose(o);
  std::printf("harness: %llu vectors in %llu cycles\n", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(cycles));
  return 0;
}
