// Seeded random laws in the native dialect, for tests and benchmarks.
#pragma once

#include <fmt/format.h>

#include <random>
#include <set>
#include <string>
#include <vector>

namespace shiftlaw::testing {

struct RandomLawShape {
  int inputs = 3, outputs = 1, terms = 12, degree = 3;
  bool sbqCoefficients = true; ///< SBQ-grid values; otherwise 5-decimal values
};

inline std::string randomLaw(uint64_t seed, RandomLawShape s) {
  std::mt19937_64 rng(seed);
  std::string text = fmt::format("# random law, seed {}\n", seed);
  std::vector<std::string> names;
  for (int i = 0; i < s.inputs; ++i) {
    names.push_back(fmt::format("x{}", i));
    std::uniform_int_distribution<int> lo(-40, -1), hi(1, 40);
    text += fmt::format("input x{} in [{}, {}]\n", i, lo(rng) / 10.0, hi(rng) / 10.0);
  }
  for (int o = 0; o < s.outputs; ++o)
    text += fmt::format("output u{} in [-4, 4]\n", o);
  for (int o = 0; o < s.outputs; ++o) {
    std::set<std::vector<int>> used;
    std::string rhs;
    for (int t = 0; t < s.terms; ++t) {
      std::vector<int> e(static_cast<size_t>(s.inputs), 0);
      std::uniform_int_distribution<int> deg(0, s.degree), var(0, s.inputs - 1);
      int d = deg(rng);
      for (int k = 0; k < d; ++k)
        ++e[static_cast<size_t>(var(rng))];
      if (!used.insert(e).second) continue;
      std::string coeff;
      if (s.sbqCoefficients) {
        std::uniform_int_distribution<int> a(-6, 2), sign(0, 1), two(0, 2);
        int ea = a(rng), eb = a(rng);
        double v =
            std::ldexp(1.0, ea) + (two(rng) ? (sign(rng) ? 1 : -1) * std::ldexp(1.0, eb) : 0);
        coeff = fmt::format("{}{}", sign(rng) ? "-" : "", v);
      } else {
        std::uniform_int_distribution<int> v(-300000, 300000);
        coeff = fmt::format("{:.5f}", v(rng) / 100000.0);
      }
      std::string mono;
      for (int i = 0; i < s.inputs; ++i)
        if (e[static_cast<size_t>(i)])
          mono += fmt::format("*{}^{}", names[static_cast<size_t>(i)], e[static_cast<size_t>(i)]);
      rhs += fmt::format(" + ({}){}", coeff, mono);
    }
    text += fmt::format("u{} = 0{}\n", o, rhs);
  }
  return text;
}

} // namespace shiftlaw::testing
