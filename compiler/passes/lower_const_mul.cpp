// lower-const-mul: every multiplication by a constant becomes shifts and adds.
//
// Requires: cmul constants are dyadic (imm0 * 2^imm1).
// Guarantees: no CMul remains; bit-exact, since shifts and adds are exact.
//
// Transformations:
//   cmul(a, c) -> sum_i s_i * shift(a, e_i)   where c = sum_i s_i 2^e_i is the CSD form of c
// The CSD (non-adjacent) form has the fewest nonzero digits, so SBQ coefficients cost at most
// one adder each; balance-sums later merges these sums into the surrounding adder tree.
#include "compiler/law/coefficients.h"
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

namespace shiftlaw::passes {

using namespace ir;

Module lowerConstMul(const Module& m) {
  Module out = rebuild(m, [](Builder& b, const Op& op) -> ValueId {
    if (op.kind != OpKind::CMul) return keep(b, op);
    mpq_class c = mpq_class(op.imm0) * pow2(static_cast<int>(op.imm1));
    std::vector<SignedDigit> digits = csdDigits(c);
    ValueId acc;
    int accSign = 1;
    for (const SignedDigit& d : digits) {
      ValueId term = b.shift(op.a, d.exponent, op.name.empty() ? "" : op.name + "_s");
      if (!acc.valid()) {
        acc = term;
        accSign = d.sign;
      } else if (d.sign == accSign) {
        acc = b.add(acc, term, op.name); // (+a) + (+t) or -((a) + (t))
      } else {
        acc = b.sub(acc, term, op.name); // a - t, or -(a - t) = -a + t
      }
    }
    return accSign < 0 ? b.neg(acc, op.name) : acc;
  });
  out.stage.constMulsLowered = true;
  return out;
}

} // namespace shiftlaw::passes
