#include "master/scheduler/scheduler.h"

#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

// The dispatch rules of proto/PROTOCOL.md (Credit, Work and leases, Backups, Result), driven
// with made-up times: no sockets, no sleeps.
namespace simloid::master {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using TimePoint = Scheduler::TimePoint;

// Any fixed point: the scheduler only compares times it was given.
const TimePoint t0 = TimePoint{} + std::chrono::hours(1);

constexpr int64_t kRun = 7;

std::vector<Scheduler::ItemStart> Open(size_t n) { return std::vector<Scheduler::ItemStart>(n); }

// A running run of `population` open items at generation 0, 10 s per episode.
Scheduler WithRun(size_t population, uint32_t episodes = 1) {
  Scheduler s;
  s.AddRun(kRun, RunMode::kRunning, {10, episodes});
  s.StartGeneration(kRun, 0, Open(population));
  return s;
}

WorkKey Key(uint32_t index, uint64_t generation = 0) { return {kRun, generation, index}; }

TEST(SchedulerTest, SessionCapIsHalfThePopulationForProvenSessionsAndOneOtherwise) {
  Scheduler s = WithRun(10);
  s.Open("proven", true, 100);
  s.Open("new", false, 100);
  EXPECT_EQ(s.Cap("proven"), 5u);  // ceil(10 / 2)
  EXPECT_EQ(s.credit("proven"), 5u);
  EXPECT_EQ(s.Cap("new"), 1u);
  EXPECT_EQ(s.credit("new"), 1u);

  Scheduler big = WithRun(1000);
  big.Open("proven", true, 1000);
  EXPECT_EQ(big.Cap("proven"), kMaxSessionItems);
  EXPECT_EQ(big.credit("proven"), kMaxSessionItems);

  Scheduler one = WithRun(1);
  one.Open("proven", true, 5);
  EXPECT_EQ(one.credit("proven"), 1u);
}

TEST(SchedulerTest, CreditAddsUpToTheCapAndNeverWraps) {
  Scheduler s = WithRun(10);  // cap 5
  s.Open("w", true, 1);
  s.AddCredit("w", 1);
  s.AddCredit("w", 2);
  EXPECT_EQ(s.credit("w"), 4u);  // 1 + 1 + 2
  s.AddCredit("w", 2);
  EXPECT_EQ(s.credit("w"), 5u);  // the sixth is discarded, not saved
  s.AddCredit("w", std::numeric_limits<uint32_t>::max());
  s.AddCredit("w", std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(s.credit("w"), 5u);

  // Credit plus live leases stay within the cap: a worker holding five gets no more.
  EXPECT_EQ(s.Dispatch(t0).size(), 5u);
  EXPECT_EQ(s.held("w"), 5u);
  s.AddCredit("w", 3);
  EXPECT_EQ(s.credit("w"), 0u);
  EXPECT_TRUE(s.Dispatch(t0).empty());
  // A result gives its credit back once its lease is gone.
  s.Complete(Key(0), 1);
  EXPECT_FALSE(s.EndLease("w", Key(0), 1).has_value());
  EXPECT_EQ(s.credit("w"), 1u);
  ASSERT_EQ(s.Dispatch(t0).size(), 1u);
}

TEST(SchedulerTest, ProvingGrantsWhatTheSessionAnnounced) {
  Scheduler s = WithRun(10);
  s.Open("w", false, 4);
  EXPECT_EQ(s.credit("w"), 1u);
  ASSERT_EQ(s.Dispatch(t0).size(), 1u);
  EXPECT_EQ(s.credit("w"), 0u);
  s.Prove("w");
  EXPECT_TRUE(s.proven("w"));
  EXPECT_EQ(s.credit("w"), 3u);  // 4 announced, 1 held
}

TEST(SchedulerTest, SessionsTakeTurnsOneItemAtATime) {
  Scheduler s = WithRun(4);
  s.Open("a", true, 2);
  s.Open("b", true, 2);
  const std::vector<Assignment> sent = s.Dispatch(t0);
  ASSERT_EQ(sent.size(), 4u);
  EXPECT_EQ(sent[0].session, "a");
  EXPECT_EQ(sent[1].session, "b");
  EXPECT_EQ(sent[2].session, "a");
  EXPECT_EQ(sent[3].session, "b");
  for (uint32_t k = 0; k < 4; ++k) {
    EXPECT_EQ(sent[k].key, Key(k));
    EXPECT_EQ(sent[k].attempt, 1u);
    EXPECT_FALSE(sent[k].backup);
  }
}

TEST(SchedulerTest, LeaseLengthIsTheWallLimitTimesEpisodesPlusGraceTimesItemsHeld) {
  // K = 3 episodes of at most 10 s: (3 x 10 s + 30 s) per item, one more for each already held.
  EXPECT_EQ(Scheduler::LeaseLength({10, 3}, 0), milliseconds(60000));
  EXPECT_EQ(Scheduler::LeaseLength({10, 3}, 2), milliseconds(180000));
  EXPECT_EQ(Scheduler::LeaseLength({10, 1}, 0), milliseconds(40000));
  EXPECT_EQ(Scheduler::LeaseLength({10, 0}, 0), milliseconds(40000));  // unset K means 1
  EXPECT_EQ(Scheduler::LeaseLength({0.5, 1}, 0), milliseconds(30500));

  Scheduler s = WithRun(10, 3);
  s.Open("w", true, 2);
  const std::vector<Assignment> sent = s.Dispatch(t0);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].lease, milliseconds(60000));
  EXPECT_EQ(sent[1].lease, milliseconds(120000));
  // The deadline is the lease: K episodes do not expire at one episode's limit.
  EXPECT_TRUE(s.Expire(t0 + seconds(41), nullptr).empty());
  EXPECT_EQ(s.held("w"), 2u);
  std::vector<ExpiredLease> expired;
  s.Expire(t0 + milliseconds(60000), &expired);
  EXPECT_TRUE(expired.empty());  // at the deadline, not yet past it
  s.Expire(t0 + milliseconds(60001), &expired);
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].key, Key(0));
  EXPECT_EQ(expired[0].session, "w");
}

TEST(SchedulerTest, ExpiryReturnsTheCreditAndCountsTheAttempt) {
  Scheduler s = WithRun(10);
  s.Open("w", true, 1);
  const std::vector<Assignment> sent = s.Dispatch(t0);
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(s.credit("w"), 0u);
  EXPECT_EQ(s.attempts(Key(0)), 1u);

  std::vector<ExpiredLease> expired;
  const std::vector<ItemChange> changes = s.Expire(t0 + sent[0].lease + milliseconds(1), &expired);
  ASSERT_EQ(expired.size(), 1u);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].key, Key(0));
  EXPECT_FALSE(changes[0].failed);
  EXPECT_EQ(changes[0].attempts, 1u);
  EXPECT_EQ(s.credit("w"), 1u);
  EXPECT_EQ(s.held("w"), 0u);
  EXPECT_EQ(s.leases_in_flight(), 0u);
  EXPECT_TRUE(s.queued(Key(0)));
  EXPECT_FALSE(s.Holds("w", Key(0)));

  // Back to the front of the queue: it has waited longest; its dispatch number goes on.
  const std::vector<Assignment> again = s.Dispatch(t0 + seconds(50));
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].key, Key(0));
  EXPECT_EQ(again[0].attempt, 2u);
  EXPECT_EQ(s.attempts(Key(0)), 2u);
}

TEST(SchedulerTest, ExpiredCreditStaysWithinTheCap) {
  Scheduler s = WithRun(4);  // cap 2
  s.Open("w", true, 2);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);
  s.AddCredit("w", 5);
  EXPECT_EQ(s.credit("w"), 0u);
  s.Expire(t0 + seconds(1000), nullptr);
  EXPECT_EQ(s.held("w"), 0u);
  EXPECT_EQ(s.credit("w"), 2u);
}

TEST(SchedulerTest, AnItemFailsAfterFiveAttemptsOfProvenSessions) {
  Scheduler s = WithRun(1);
  s.Open("w", true, 1);
  TimePoint now = t0;
  for (uint32_t attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    const std::vector<Assignment> sent = s.Dispatch(now);
    ASSERT_EQ(sent.size(), 1u) << "attempt " << attempt;
    EXPECT_EQ(sent[0].attempt, attempt);
    now += sent[0].lease + milliseconds(1);
    const std::vector<ItemChange> changes = s.Expire(now, nullptr);
    ASSERT_EQ(changes.size(), 1u);
    EXPECT_EQ(changes[0].attempts, attempt);
    EXPECT_EQ(changes[0].failed, attempt == kMaxAttempts) << "attempt " << attempt;
  }
  EXPECT_FALSE(s.open(Key(0)));
  EXPECT_FALSE(s.queued(Key(0)));
  EXPECT_EQ(s.credit("w"), 1u);
  EXPECT_TRUE(s.DispatchWithBackups(now + seconds(100)).empty());
}

TEST(SchedulerTest, StrangersThatVanishDoNotFailAnItem) {
  Scheduler s = WithRun(1);
  TimePoint now = t0;
  for (int k = 0; k < 3 * static_cast<int>(kMaxAttempts); ++k) {
    const std::string who = "stranger" + std::to_string(k);
    s.Open(who, false, 1);
    ASSERT_EQ(s.Dispatch(now).size(), 1u);
    const std::vector<ItemChange> changes = s.Close(who);
    ASSERT_EQ(changes.size(), 1u);
    EXPECT_FALSE(changes[0].failed);
    now += seconds(1);
  }
  EXPECT_EQ(s.attempts(Key(0)), 0u);
  EXPECT_TRUE(s.open(Key(0)));
  EXPECT_TRUE(s.queued(Key(0)));
}

TEST(SchedulerTest, AnEpisodeErrorCountsLikeAnExpiry) {
  Scheduler s = WithRun(1);
  s.Open("w", true, 1);
  for (uint32_t attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    ASSERT_EQ(s.Dispatch(t0).size(), 1u);
    // The result came but did not count (error, bad numbers): the lease ends, credit returns.
    const std::optional<ItemChange> change = s.EndLease("w", Key(0), 1);
    ASSERT_TRUE(change.has_value());
    EXPECT_EQ(change->failed, attempt == kMaxAttempts);
  }
  EXPECT_FALSE(s.open(Key(0)));
}

TEST(SchedulerTest, BackupsOnlyWhenNothingIsQueuedAndOfTheOldestLease) {
  Scheduler s = WithRun(4);  // cap 2
  s.Open("a", true, 1);
  ASSERT_EQ(s.Dispatch(t0).size(), 1u);  // a: #0 at t0
  s.Open("b", true, 1);
  s.Open("idle", true, 0);
  // Items are queued: the idle session, given credit, gets a queued one, not a copy.
  s.AddCredit("idle", 1);
  std::vector<Assignment> sent = s.DispatchWithBackups(t0 + seconds(5));
  ASSERT_EQ(sent.size(), 2u);
  for (const Assignment& a : sent) EXPECT_FALSE(a.backup);
  EXPECT_EQ(sent[0].session, "b");
  EXPECT_EQ(sent[0].key, Key(1));
  EXPECT_EQ(sent[1].session, "idle");
  EXPECT_EQ(sent[1].key, Key(2));
  s.AddCredit("a", 1);
  sent = s.Dispatch(t0 + seconds(5));  // a: #3, the queue is empty now
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].key, Key(3));
  EXPECT_EQ(s.queue_depth(), 0u);

  // A plain dispatch never sends copies.
  s.Open("c", true, 1);
  EXPECT_TRUE(s.Dispatch(t0 + seconds(10)).empty());
  // Every lease is older than kBackupMinAge: the oldest (a's #0) is copied, to c only.
  sent = s.DispatchWithBackups(t0 + seconds(10));
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].session, "c");
  EXPECT_EQ(sent[0].key, Key(0));
  EXPECT_TRUE(sent[0].backup);
  EXPECT_EQ(sent[0].attempt, 2u);
  EXPECT_EQ(s.live_leases(Key(0)), 2u);
  EXPECT_TRUE(s.Holds("a", Key(0)));
  EXPECT_TRUE(s.Holds("c", Key(0)));
  // Never a copy of what the session holds itself: c's next is the next oldest lease.
  s.AddCredit("c", 1);
  sent = s.DispatchWithBackups(t0 + seconds(11));
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].session, "c");
  EXPECT_EQ(sent[0].key, Key(1));
}

TEST(SchedulerTest, NoBackupOfYoungLeasesNorBeyondThreeCopies) {
  Scheduler s = WithRun(2);  // cap 1
  s.Open("a", true, 1);
  s.Open("b", true, 1);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);  // a: #0, b: #1
  s.Open("c", true, 1);
  EXPECT_TRUE(s.DispatchWithBackups(t0 + milliseconds(999)).empty());  // younger than 1 s
  std::vector<Assignment> sent = s.DispatchWithBackups(t0 + seconds(2));
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].key, Key(0));

  // d and e: #0 is copied up to kMaxCopies live leases, then the next oldest.
  s.Open("d", true, 1);
  s.Open("e", true, 1);
  sent = s.DispatchWithBackups(t0 + seconds(3));
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].session, "d");
  EXPECT_EQ(sent[0].key, Key(0));
  EXPECT_EQ(sent[1].session, "e");
  EXPECT_EQ(sent[1].key, Key(1));  // #0 has kMaxCopies live leases
  EXPECT_EQ(s.live_leases(Key(0)), kMaxCopies);
}

TEST(SchedulerTest, NoBackupBeforeTwiceTheMeanEpisodeTime) {
  Scheduler s = WithRun(4);  // cap 2
  s.Open("a", true, 2);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);  // #0, #1
  s.Open("b", true, 2);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);  // #2, #3
  s.Complete(Key(2), 8);                 // mean episode 8 s: copies after 16 s
  ASSERT_FALSE(s.EndLease("b", Key(2), 1).has_value());
  EXPECT_DOUBLE_EQ(s.mean_episode_seconds(kRun), 8);
  EXPECT_TRUE(s.DispatchWithBackups(t0 + seconds(15)).empty());
  const std::vector<Assignment> sent = s.DispatchWithBackups(t0 + seconds(17));
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].key, Key(0));
  // A report past the wall limit counts as the limit, so it cannot postpone backups for good.
  s.Complete(Key(3), 1e9);
  EXPECT_DOUBLE_EQ(s.mean_episode_seconds(kRun), 0.3 * 10 + 0.7 * 8);
}

TEST(SchedulerTest, OnlyALiveLeaseHolderMayComplete) {
  Scheduler s = WithRun(2);
  s.Open("holder", true, 1);
  s.Open("other", true, 1);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);  // holder: #0, other: #1
  EXPECT_TRUE(s.Holds("holder", Key(0)));
  EXPECT_FALSE(s.Holds("other", Key(0)));
  EXPECT_FALSE(s.Holds("stranger", Key(0)));          // never said hello
  EXPECT_FALSE(s.Holds("holder", Key(0, 1)));         // another generation
  EXPECT_FALSE(s.Holds("holder", {kRun + 1, 0, 0}));  // another run
  // A non-holder's result ends no one's lease.
  EXPECT_FALSE(s.EndLease("other", Key(0), 0).has_value());
  EXPECT_FALSE(s.EndLease("stranger", Key(0), 0).has_value());
  EXPECT_EQ(s.live_leases(Key(0)), 1u);
  EXPECT_TRUE(s.Holds("holder", Key(0)));
  // Once expired, the former holder holds nothing either.
  s.Expire(t0 + seconds(100), nullptr);
  EXPECT_FALSE(s.Holds("holder", Key(0)));
}

TEST(SchedulerTest, ACountedResultIsNotRequeuedNorCopied) {
  Scheduler s = WithRun(2);
  s.Open("a", true, 1);
  s.Open("b", true, 1);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);
  s.Open("c", true, 1);
  ASSERT_EQ(s.DispatchWithBackups(t0 + seconds(2)).size(), 1u);  // c copies #0
  s.Complete(Key(0), 1);
  EXPECT_FALSE(s.EndLease("a", Key(0), 1).has_value());
  // The copy's holder still holds it (its result is a duplicate, compared bit-wise).
  EXPECT_TRUE(s.Holds("c", Key(0)));
  EXPECT_TRUE(s.Close("c").empty());
  EXPECT_FALSE(s.queued(Key(0)));
  EXPECT_FALSE(s.open(Key(0)));
}

TEST(SchedulerTest, GoodbyeReturnsEveryLeaseAndACopyStaysWithItsOtherHolder) {
  Scheduler s = WithRun(4);  // cap 2
  s.Open("a", true, 2);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);  // a: #0, #1
  s.Open("b", true, 2);
  ASSERT_EQ(s.Dispatch(t0).size(), 2u);  // b: #2, #3
  s.Open("c", true, 1);
  ASSERT_EQ(s.DispatchWithBackups(t0 + seconds(2)).size(), 1u);  // c copies #0
  const std::vector<ItemChange> changes = s.Close("a");
  ASSERT_EQ(changes.size(), 1u);  // #1 only: c still holds #0
  EXPECT_EQ(changes[0].key, Key(1));
  EXPECT_FALSE(s.HasSession("a"));
  EXPECT_TRUE(s.queued(Key(1)));
  EXPECT_FALSE(s.queued(Key(0)));
  EXPECT_EQ(s.leases_in_flight(), 3u);
}

TEST(SchedulerTest, ANewHelloReturnsTheOldLeasesAndStartsCreditAfresh) {
  Scheduler s = WithRun(10);  // cap 5
  s.Open("w", true, 3);
  ASSERT_EQ(s.Dispatch(t0).size(), 3u);
  const std::vector<ItemChange> changes = s.Open("w", true, 1);
  ASSERT_EQ(changes.size(), 3u);
  EXPECT_EQ(s.held("w"), 0u);
  EXPECT_EQ(s.credit("w"), 1u);
  for (uint32_t k = 0; k < 3; ++k) EXPECT_TRUE(s.queued(Key(k)));
  // Re-queued to the front: the next Work is one of them again.
  const std::vector<Assignment> sent = s.Dispatch(t0);
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_LT(sent[0].key.index, 3u);
  EXPECT_EQ(sent[0].attempt, 2u);
}

TEST(SchedulerTest, PausedRunsWaitEndedRunsRequeueNothing) {
  Scheduler s = WithRun(2);
  s.Open("w", true, 1);
  s.SetMode(kRun, RunMode::kPaused);
  EXPECT_TRUE(s.DispatchWithBackups(t0).empty());
  EXPECT_EQ(s.queue_depth(), 0u);  // paused runs' items are not counted as waiting
  s.SetMode(kRun, RunMode::kRunning);
  EXPECT_EQ(s.queue_depth(), 2u);
  ASSERT_EQ(s.Dispatch(t0).size(), 1u);
  s.SetMode(kRun, RunMode::kEnded);
  EXPECT_EQ(s.queue_depth(), 0u);
  EXPECT_TRUE(s.Close("w").empty());
  EXPECT_FALSE(s.queued(Key(0)));
}

TEST(SchedulerTest, LeasesOfAnEarlierGenerationCompleteAndRequeueNothing) {
  Scheduler s = WithRun(2);
  s.Open("w", true, 1);
  ASSERT_EQ(s.Dispatch(t0).size(), 1u);  // #0 of generation 0
  s.StartGeneration(kRun, 1, Open(2));
  EXPECT_FALSE(s.EndLease("w", Key(0), 1).has_value());
  EXPECT_EQ(s.leases_in_flight(), 0u);
  const std::vector<Assignment> sent = s.Dispatch(t0);
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].key, Key(0, 1));
}

TEST(SchedulerTest, ARestartedGenerationQueuesOnlyOpenItemsAndKeepsTheirAttempts) {
  Scheduler s;
  s.AddRun(kRun, RunMode::kRunning, {10, 1});
  s.StartGeneration(kRun, 3, {{false, 1}, {true, 4}, {true, 0}});
  s.Open("w", true, 5);
  const std::vector<Assignment> sent = s.Dispatch(t0);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].key, Key(1, 3));
  EXPECT_EQ(sent[1].key, Key(2, 3));
  // #1 had 4 attempts stored: this was its fifth.
  const std::vector<ItemChange> changes = s.Close("w");
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_TRUE(changes[0].failed);
  EXPECT_FALSE(changes[1].failed);
}

TEST(SchedulerTest, RunsTakeTurns) {
  Scheduler s;
  s.AddRun(1, RunMode::kRunning, {10, 1});
  s.AddRun(2, RunMode::kRunning, {10, 1});
  s.StartGeneration(1, 0, Open(4));
  s.StartGeneration(2, 0, Open(4));
  s.Open("w", true, 4);
  const std::vector<Assignment> sent = s.Dispatch(t0);
  ASSERT_EQ(sent.size(), 2u);  // cap: ceil(4 / 2)
  EXPECT_NE(sent[0].key.run, sent[1].key.run);
}

TEST(SchedulerTest, RemovingARunForgetsItsLeases) {
  Scheduler s = WithRun(2);
  s.Open("w", true, 1);
  ASSERT_EQ(s.Dispatch(t0).size(), 1u);
  s.RemoveRun(kRun);
  EXPECT_EQ(s.held("w"), 0u);
  EXPECT_EQ(s.leases_in_flight(), 0u);
  EXPECT_FALSE(s.Holds("w", Key(0)));
}

}  // namespace
}  // namespace simloid::master
