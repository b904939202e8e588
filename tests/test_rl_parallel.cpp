// Throughput machinery of the trainer: the fork-join that runs one run on two cores, results
// that are the same bits for one thread or two, the products each update really does (counted
// as they run) against the algorithm's own count, and how threads are split between runs.
#include "trainer/rl/config.h"
#include "trainer/rl/experiment.h"
#include "trainer/rl/fork_join.h"
#include "trainer/rl/mlp.h"
#include "trainer/rl/presets.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

using namespace shiftlaw;
using namespace shiftlaw::rl;

namespace {

TEST(ForkJoin, RunsBothPiecesOnTwoThreadsManyTimesOver) {
  ForkJoin fj(2);
  ASSERT_EQ(fj.threads(), 2);
  const std::thread::id caller = std::this_thread::get_id();
  long a = 0, b = 0;
  bool helperRanB = true;
  // Many short hand-offs: a lost wake-up would hang here (ctest's timeout ends it).
  for (int i = 0; i < 20000; ++i)
    fj.both([&] { a += i; },
            [&] {
              b += 2 * i;
              helperRanB = helperRanB && std::this_thread::get_id() != caller;
            });
  EXPECT_EQ(a, 20000L * 19999 / 2);
  EXPECT_EQ(b, 20000L * 19999);
  EXPECT_TRUE(helperRanB);
}

TEST(ForkJoin, OneThreadRunsBothInOrderOnTheCaller) {
  ForkJoin fj(1);
  EXPECT_EQ(fj.threads(), 1);
  std::vector<int> order;
  fj.both([&] { order.push_back(1); }, [&] { order.push_back(2); });
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(ForkJoin, RethrowsFromEitherSideAfterBothFinishAndStaysUsable) {
  ForkJoin fj(2);
  bool otherFinished = false;
  EXPECT_THROW(fj.both([&] { otherFinished = true; }, [] { throw std::runtime_error("helper"); }),
               std::runtime_error);
  EXPECT_TRUE(otherFinished);
  otherFinished = false;
  EXPECT_THROW(fj.both([] { throw std::logic_error("caller"); }, [&] { otherFinished = true; }),
               std::logic_error);
  EXPECT_TRUE(otherFinished);
  int x = 0;
  fj.both([&] { x += 1; }, [&] { x += 0; });
  EXPECT_EQ(x, 1);
}

TEST(ForkJoin, NestedCallsRunTheirPiecesInOrder) {
  ForkJoin fj(2);
  std::vector<int> inner;
  int outer = 0;
  fj.both([&] { fj.both([&] { inner.push_back(1); }, [&] { inner.push_back(2); }); },
          [&] { outer = 7; });
  EXPECT_EQ(inner, (std::vector<int>{1, 2}));
  EXPECT_EQ(outer, 7);
}

RunConfig offPolicyRun(const std::string& algo, std::vector<int> net, int batch, long steps,
                       long learningStarts) {
  RunConfig r = presetGrid("zoo", sim::EnvId::Pendulum, algo)[0];
  r.seed = 3;
  r.steps = steps;
  r.sac.net = r.td3.net = std::move(net);
  r.sac.batchSize = r.td3.batchSize = batch;
  r.sac.learningStarts = r.td3.learningStarts = learningStarts;
  return r;
}

class ThreadsPerRun : public ::testing::TestWithParam<std::string> {};

// Large enough layers (256 x 256 x 32 multiply-adds) that the backward passes also split.
TEST_P(ThreadsPerRun, TwoThreadsGiveTheSameBitsAsOne) {
  RunConfig one = offPolicyRun(GetParam(), {256, 256}, 32, 300, 100), two = one;
  two.threadsPerRun = 2;
  TrainResult a = train(sim::EnvId::Pendulum, {}, one);
  TrainResult b = train(sim::EnvId::Pendulum, {}, two);
  ASSERT_FALSE(a.diverged) << a.divergence;
  EXPECT_TRUE(a.policy.actor.params == b.policy.actor.params);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i)
    EXPECT_EQ(a.curve[i].meanReturn, b.curve[i].meanReturn);
}

INSTANTIATE_TEST_SUITE_P(OffPolicy, ThreadsPerRun, ::testing::Values("sac", "td3"));

/// Multiply-adds per sample of a network's layers, from its widths.
struct Macs {
  long all = 0, first = 0;
};
Macs macs(const std::vector<int>& widths) {
  Macs m;
  for (size_t l = 0; l + 1 < widths.size(); ++l)
    m.all += static_cast<long>(widths[l]) * widths[l + 1];
  m.first = static_cast<long>(widths[0]) * widths[1];
  return m;
}

// The products each update needs, counted from the algorithms (SB3's SAC and TD3 updates, as
// sac.cpp and td3.cpp describe them), in multiply-adds per sample. A forward pass costs the
// network's MACs; a backward pass costs them once for the weight gradients and once, less
// the first layer, for the gradient passed down; a gradient through a network held fixed
// (the actor's loss through the critics) passes down through every layer and forms no weight
// gradients. Pendulum: 3 observations, 1 action; asymmetric widths catch a transposed count.
TEST(ProductCount, SacDoesExactlyTheProductsItsUpdateNeeds) {
  const long steps = 80, starts = 50, gradientSteps = steps - starts, batch = 16;
  Macs actor = macs({3, 32, 24, 2}), critic = macs({4, 32, 24, 1});
  long perSample = actor.all                                          // the actor on the batch
                   + actor.all                                        // ... and on the next states
                   + 2 * critic.all                                   // both target critics
                   + 2 * (2 * critic.all + critic.all - critic.first) // both critics' steps
                   + 2 * (critic.all + critic.all)        // the actor's loss through both
                   + actor.all + actor.all - actor.first; // the actor's step
  uint64_t expected = 2 * static_cast<uint64_t>(perSample * batch * gradientSteps +
                                                actor.all * (steps - starts)); // + acting
  uint64_t before = Mlp::productFlops();
  TrainResult t = train(sim::EnvId::Pendulum, {}, offPolicyRun("sac", {32, 24}, 16, steps, starts));
  ASSERT_FALSE(t.diverged);
  EXPECT_EQ(Mlp::productFlops() - before, expected);
}

TEST(ProductCount, Td3DoesExactlyTheProductsItsUpdateNeeds) {
  const long steps = 80, starts = 50, gradientSteps = steps - starts, batch = 16;
  Macs actor = macs({3, 32, 24, 1}), critic = macs({4, 32, 24, 1});
  long perStep = actor.all                                           // target actor, next states
                 + 2 * critic.all                                    // both target critics
                 + 2 * (2 * critic.all + critic.all - critic.first); // both critics' steps
  long perActorUpdate = actor.all + critic.all + critic.all          // actor, Q1, Q1's gradient
                        + actor.all + actor.all - actor.first;       // the actor's step
  long actorUpdates = gradientSteps / 2;                             // policy_delay 2
  uint64_t expected = 2 * static_cast<uint64_t>(perStep * batch * gradientSteps +
                                                perActorUpdate * batch * actorUpdates +
                                                actor.all * (steps - starts));
  uint64_t before = Mlp::productFlops();
  TrainResult t = train(sim::EnvId::Pendulum, {}, offPolicyRun("td3", {32, 24}, 16, steps, starts));
  ASSERT_FALSE(t.diverged);
  EXPECT_EQ(Mlp::productFlops() - before, expected);
}

TEST(ThreadsPerRunRule, ASingleRunGetsTheSpareThreadAndAGridDoesNot) {
  ExperimentOptions o;
  o.threads = 2;
  EXPECT_EQ(threadsPerRun(o, 1), 2); // one teacher on a two-core laptop
  EXPECT_EQ(threadsPerRun(o, 2), 1);
  EXPECT_EQ(threadsPerRun(o, 9), 1);
  o.threads = 1;
  EXPECT_EQ(threadsPerRun(o, 1), 1);
  o.threads = 8;
  EXPECT_EQ(threadsPerRun(o, 3), 2); // never more than two: the unit is the twin critics
  o.threadsPerRun = 1;
  EXPECT_EQ(threadsPerRun(o, 1), 1); // asked for explicitly
}

} // namespace
