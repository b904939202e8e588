// Exhaustive search of the tiling space (compiler/passes/factor_exact.h).
//
// Two nested searches over sets of monomials, kept as 64-bit masks over the law's "universe"
// (every divisor of degree >= 2 of a term of degree >= 2). The outer one enumerates factor
// trees: for a polynomial, every term of degree >= 2 goes flat or under one input dividing it,
// and each input's quotient is searched the same way (memoised on its term set). A tree's
// result is (Horner steps, flat monomials); an option that another dominates (no more steps,
// a subset of the flat monomials) is dropped. The inner one prices a set of flat monomials by
// its smallest product DAG: a set S containing the targets in which every member is the product
// of two members or inputs. A product's factors divide it, so only divisors of the targets can
// help, and S is searched by the number of extra members, fewest first.
#include "compiler/passes/factor_exact.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>

namespace shiftlaw::passes {

namespace {

using Mask = uint64_t;

bool divides(const Monomial& d, const Monomial& m) {
  for (size_t i = 0; i < m.size(); ++i)
    if (d[i] > m[i]) return false;
  return true;
}

/// The monomials of degree >= 2 the search can meet, each with its ways to be one product.
class Universe {
public:
  /// False when there are more than 64.
  bool build(const std::set<Monomial>& terms) {
    std::set<Monomial> all;
    for (const Monomial& t : terms)
      forEachDivisor(t, [&](const Monomial& d) {
        if (degree(d) >= 2) all.insert(d);
      });
    if (all.size() > 64) return false;
    monomials_.assign(all.begin(), all.end());
    for (size_t i = 0; i < monomials_.size(); ++i)
      index_[monomials_[i]] = static_cast<int>(i);
    // splits_[i]: factor pairs (as indices, -1 for an input) whose product is monomial i.
    splits_.resize(monomials_.size());
    for (size_t i = 0; i < monomials_.size(); ++i) {
      const Monomial& m = monomials_[i];
      forEachDivisor(m, [&](const Monomial& a) {
        Monomial b = quotient(m, a);
        if (degree(a) == 0 || degree(b) == 0 || a > b) return;
        splits_[i].push_back({indexOrInput(a), indexOrInput(b)});
      });
    }
    return true;
  }

  size_t size() const { return monomials_.size(); }
  const Monomial& operator[](int i) const { return monomials_[static_cast<size_t>(i)]; }
  int index(const Monomial& m) const { return index_.at(m); }
  Mask mask(const std::set<Monomial>& ms) const {
    Mask k = 0;
    for (const Monomial& m : ms)
      if (degree(m) >= 2) k |= Mask{1} << index(m);
    return k;
  }

  /// Whether every member of s splits into members of s or inputs.
  bool closed(Mask s) const {
    for (Mask rest = s; rest; rest &= rest - 1) {
      int i = std::countr_zero(rest);
      bool ok = false;
      for (auto [a, b] : splits_[static_cast<size_t>(i)])
        if ((a < 0 || (s >> a & 1)) && (b < 0 || (s >> b & 1))) {
          ok = true;
          break;
        }
      if (!ok) return false;
    }
    return true;
  }

  /// Members of degree >= 2 dividing some member of s, s excluded.
  Mask divisors(Mask s) const {
    Mask d = 0;
    for (Mask rest = s; rest; rest &= rest - 1) {
      const Monomial& t = monomials_[static_cast<size_t>(std::countr_zero(rest))];
      for (size_t j = 0; j < monomials_.size(); ++j)
        if (divides(monomials_[j], t)) d |= Mask{1} << j;
    }
    return d & ~s;
  }

private:
  int indexOrInput(const Monomial& m) const { return degree(m) == 1 ? -1 : index_.at(m); }

  std::vector<Monomial> monomials_;
  std::map<Monomial, int> index_;
  std::vector<std::vector<std::pair<int, int>>> splits_;
};

/// The smallest closed superset of `targets` (exact; see the file comment), or nothing when
/// `work` (closure checks, shared with the caller's budget) passes `limit`.
std::optional<Mask> smallestDag(const Universe& u, Mask targets, long& work, long limit) {
  if (targets == 0) return Mask{0};
  Mask poolMask = u.divisors(targets);
  std::vector<int> pool;
  for (Mask rest = poolMask; rest; rest &= rest - 1)
    pool.push_back(std::countr_zero(rest));
  std::function<bool(Mask&, size_t, int)> extend = [&](Mask& s, size_t from, int extra) {
    if (extra == 0) return ++work <= limit && u.closed(s);
    for (size_t i = from; i < pool.size() && work <= limit; ++i) {
      s |= Mask{1} << pool[i];
      if (extend(s, i + 1, extra - 1)) return true;
      s &= ~(Mask{1} << pool[i]);
    }
    return false;
  };
  for (int extra = 0; extra <= static_cast<int>(pool.size()); ++extra) {
    Mask s = targets;
    if (extend(s, 0, extra)) return s;
    if (work > limit) return std::nullopt;
  }
  return std::nullopt; // unreachable: the whole pool is always closed
}

struct Option {
  int steps = 0;
  Mask flat = 0;
  std::vector<int8_t> choice; ///< per term of degree >= 2: -1 flat, else the input it goes under
  std::vector<int> picks;     ///< per input with a non-empty quotient: its option's index
};

class TreeSearch {
public:
  TreeSearch(const Universe& u, size_t numVars, long budget)
      : u_(u), numVars_(numVars), budget_(budget) {}

  long configurations() const { return configurations_; }
  bool exhausted() const { return configurations_ > budget_; }

  /// The undominated factor trees of a polynomial whose terms of degree >= 2 are `terms`.
  const std::vector<Option>& options(Mask terms) {
    if (auto it = memo_.find(terms); it != memo_.end()) return it->second;
    std::vector<int> list;
    for (Mask rest = terms; rest; rest &= rest - 1)
      list.push_back(std::countr_zero(rest));
    std::vector<int8_t> choice(list.size(), -1);
    std::map<Mask, Option> found;
    assign(list, choice, 0, found);
    return memo_[terms] = pareto(std::move(found));
  }

private:
  static std::vector<Option> pareto(std::map<Mask, Option> found) {
    std::vector<Option> all;
    for (auto& [flat, o] : found)
      all.push_back(std::move(o));
    std::vector<Option> kept;
    for (size_t i = 0; i < all.size(); ++i) {
      bool dominated = false;
      for (size_t j = 0; j < all.size() && !dominated; ++j) {
        const Option &a = all[j], &b = all[i];
        dominated = j != i && a.steps <= b.steps && (a.flat & ~b.flat) == 0 &&
                    (a.steps < b.steps || a.flat != b.flat);
      }
      if (!dominated) kept.push_back(std::move(all[i]));
    }
    return kept;
  }

  void assign(const std::vector<int>& list, std::vector<int8_t>& choice, size_t i,
              std::map<Mask, Option>& found) {
    if (exhausted()) return;
    if (i == list.size()) {
      price(list, choice, found);
      return;
    }
    const Monomial& m = u_[list[i]];
    for (int c = -1; c < static_cast<int>(numVars_); ++c) {
      if (c >= 0 && m[static_cast<size_t>(c)] == 0) continue;
      choice[i] = static_cast<int8_t>(c);
      assign(list, choice, i + 1, found);
    }
  }

  void price(const std::vector<int>& list, const std::vector<int8_t>& choice,
             std::map<Mask, Option>& found) {
    ++configurations_;
    Mask flat = 0;
    int steps = 0;
    std::vector<const std::vector<Option>*> inner;
    for (size_t v = 0; v < numVars_; ++v) {
      Mask quotient = 0;
      bool nonConstant = false, any = false;
      for (size_t i = 0; i < list.size(); ++i) {
        if (choice[i] != static_cast<int>(v)) continue;
        any = true;
        Monomial q = u_[list[i]];
        --q[v];
        nonConstant |= degree(q) >= 1;
        if (degree(q) >= 2) quotient |= Mask{1} << u_.index(q);
      }
      if (!any) continue;
      steps += nonConstant ? 1 : 0;
      if (quotient) inner.push_back(&options(quotient));
    }
    for (size_t i = 0; i < list.size(); ++i)
      if (choice[i] < 0) flat |= Mask{1} << list[i];
    // Every combination of the quotients' options.
    std::vector<int> pick(inner.size(), 0);
    while (true) {
      if (++configurations_ > budget_) return; // combinations count against the budget too
      Mask f = flat;
      int s = steps;
      for (size_t k = 0; k < inner.size(); ++k) {
        const Option& o = (*inner[k])[static_cast<size_t>(pick[k])];
        s += o.steps;
        f |= o.flat;
      }
      auto it = found.find(f);
      if (it == found.end() || s < it->second.steps) found[f] = Option{s, f, choice, pick};
      size_t k = 0;
      while (k < inner.size() && ++pick[k] == static_cast<int>(inner[k]->size()))
        pick[k++] = 0;
      if (k == inner.size()) break;
    }
  }

  const Universe& u_;
  size_t numVars_;
  long budget_;
  long configurations_ = 0;
  std::map<Mask, std::vector<Option>> memo_;
};

/// The tree an option stands for, with p's coefficients.
std::unique_ptr<Factored> rebuild(const Polynomial& p, const Option& o, const Universe& u,
                                  TreeSearch& search) {
  auto f = std::make_unique<Factored>();
  std::vector<std::pair<Monomial, mpq_class>> high; // degree >= 2, in universe-index order
  for (const auto& [m, c] : p.terms()) {
    if (degree(m) <= 1)
      f->terms.push_back({m, c});
    else
      high.push_back({m, c});
  }
  std::sort(high.begin(), high.end(),
            [&](const auto& a, const auto& b) { return u.index(a.first) < u.index(b.first); });
  for (size_t i = 0; i < high.size(); ++i)
    if (o.choice[i] < 0) f->terms.push_back(high[i]);
  size_t pickIndex = 0;
  for (size_t v = 0; v < p.numVars(); ++v) {
    Polynomial q(p.numVars());
    bool any = false;
    for (size_t i = 0; i < high.size(); ++i) {
      if (o.choice[i] != static_cast<int>(v)) continue;
      any = true;
      Monomial m = high[i].first;
      --m[v];
      q.addTerm(m, high[i].second);
    }
    if (!any) continue;
    std::set<Monomial> quotientTerms;
    for (const auto& [m, c] : q.terms())
      if (degree(m) >= 2) quotientTerms.insert(m);
    std::unique_ptr<Factored> inner;
    if (quotientTerms.empty()) {
      inner = factorFlat(q);
    } else {
      const std::vector<Option>& opts = search.options(u.mask(quotientTerms));
      inner = rebuild(q, opts[static_cast<size_t>(o.picks[pickIndex++])], u, search);
    }
    f->steps.push_back({v, std::move(inner)});
  }
  return f;
}

std::set<Monomial> unmask(const Universe& u, Mask s) {
  std::set<Monomial> out;
  for (Mask rest = s; rest; rest &= rest - 1)
    out.insert(u[std::countr_zero(rest)]);
  return out;
}

} // namespace

std::set<Monomial> minProductDag(const std::set<Monomial>& targets) {
  std::set<Monomial> high;
  for (const Monomial& t : targets)
    if (degree(t) >= 2) high.insert(t);
  Universe u;
  if (!u.build(high)) return {}; // callers keep to small sets
  long work = 0;
  return unmask(u, *smallestDag(u, u.mask(high), work, LONG_MAX));
}

ExactFactoring exactFactoring(const std::vector<Polynomial>& outputs, long budget) {
  ExactFactoring r;
  size_t numVars = outputs.empty() ? 0 : outputs[0].numVars();
  std::set<Monomial> allTerms;
  for (const auto& p : outputs)
    for (const auto& [m, c] : p.terms())
      if (degree(m) >= 2) allTerms.insert(m);
  // The top level alone has this many trees: no point starting a search it would not finish.
  for (const auto& p : outputs) {
    double top = 1;
    for (const auto& [m, c] : p.terms()) {
      if (degree(m) < 2) continue;
      top *= 1 + std::count_if(m.begin(), m.end(), [](uint16_t e) { return e > 0; });
    }
    if (top > static_cast<double>(budget)) return r;
  }
  Universe u;
  if (!u.build(allTerms)) return r;
  TreeSearch search(u, numVars, budget);
  std::vector<std::vector<Option>> perOutput;
  for (const auto& p : outputs) {
    std::set<Monomial> terms;
    for (const auto& [m, c] : p.terms())
      if (degree(m) >= 2) terms.insert(m);
    perOutput.push_back(terms.empty() ? std::vector<Option>{Option{}}
                                      : search.options(u.mask(terms)));
    if (search.exhausted()) {
      r.configurations = search.configurations();
      return r;
    }
  }
  r.configurations = search.configurations();
  // Every combination of the outputs' options, priced by the DAG of their flat monomials.
  int best = INT32_MAX;
  std::vector<int> bestPick;
  Mask bestDag = 0;
  std::map<Mask, Mask> dagMemo;
  long work = search.configurations();
  std::vector<int> pick(perOutput.size(), 0);
  while (true) {
    if (++work > budget) {
      r.configurations = work;
      return r; // incomplete: too many combinations across outputs
    }
    Mask flat = 0;
    int steps = 0;
    for (size_t k = 0; k < perOutput.size(); ++k) {
      const Option& o = perOutput[k][static_cast<size_t>(pick[k])];
      steps += o.steps;
      flat |= o.flat;
    }
    // Each flat monomial costs at least its own product: skip what cannot win.
    if (steps + std::popcount(flat) < best) {
      auto it = dagMemo.find(flat);
      Mask dag;
      if (it != dagMemo.end()) {
        dag = it->second;
      } else {
        std::optional<Mask> found = smallestDag(u, flat, work, budget);
        if (!found) {
          r.configurations = work;
          return r;
        }
        dag = dagMemo[flat] = *found;
      }
      if (steps + std::popcount(dag) < best) {
        best = steps + std::popcount(dag);
        bestPick = pick;
        bestDag = dag;
      }
    }
    size_t k = 0;
    while (k < perOutput.size() && ++pick[k] == static_cast<int>(perOutput[k].size()))
      pick[k++] = 0;
    if (k == perOutput.size()) break;
  }
  r.configurations = work;
  r.multiplies = best;
  r.complete = true;
  r.productDag = unmask(u, bestDag);
  for (size_t o = 0; o < outputs.size(); ++o) {
    const Option& opt = perOutput[o][static_cast<size_t>(bestPick[o])];
    r.outputs.push_back(rebuild(outputs[o], opt, u, search));
  }
  return r;
}

} // namespace shiftlaw::passes
