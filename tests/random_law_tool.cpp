// Prints the seeded random law scripts/random-laws-check.sh checks: 4 inputs, 2 outputs, up
// to 30 terms, degree 4, SBQ coefficients. Usage: random_law_tool SEED
#include "support/random_law.h"

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  std::fputs(shiftlaw::testing::randomLaw(std::strtoull(argv[1], nullptr, 10), {4, 2, 30, 4, true})
                 .c_str(),
             stdout);
  return 0;
}
