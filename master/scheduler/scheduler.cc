#include "master/scheduler/scheduler.h"

#include <algorithm>

namespace simloid::master {
namespace {

using std::chrono::duration;
using std::chrono::duration_cast;
using std::chrono::milliseconds;

// Weight of the newest sample in the episode-time average.
constexpr double kEwmaWeight = 0.3;

}  // namespace

milliseconds Scheduler::LeaseLength(const Limits& limits, size_t held) {
  // One item is the genome's evaluation.episodes episodes, each capped by the wall limit.
  const double wall_limit = limits.wall_limit_seconds * std::max(1u, limits.episodes);
  return duration_cast<milliseconds>(duration<double>(wall_limit) + kLeaseGrace) *
         static_cast<int64_t>(1 + held);
}

// --- Runs. ---

void Scheduler::AddRun(int64_t run, RunMode mode, const Limits& limits) {
  Run& r = runs_[run];
  r.mode = mode;
  r.limits = limits;
}

void Scheduler::SetLimits(int64_t run, const Limits& limits) {
  if (auto it = runs_.find(run); it != runs_.end()) it->second.limits = limits;
}

void Scheduler::SetMode(int64_t run, RunMode mode) {
  auto it = runs_.find(run);
  if (it == runs_.end()) return;
  Run& r = it->second;
  r.mode = mode;
  if (mode == RunMode::kEnded) {
    r.queue.clear();
    for (Item& i : r.items) i.queued = false;
  }
}

void Scheduler::StartGeneration(int64_t run, uint64_t generation,
                                const std::vector<ItemStart>& items) {
  Run& r = runs_[run];
  r.generation = generation;
  r.items.assign(items.size(), Item{});
  r.queue.clear();
  for (uint32_t k = 0; k < items.size(); ++k) {
    Item& i = r.items[k];
    i.open = items[k].open;
    i.attempts = items[k].attempts;
    if (i.open && r.mode != RunMode::kEnded) {
      r.queue.push_back(k);
      i.queued = true;
    }
  }
}

void Scheduler::RemoveRun(int64_t run) {
  for (auto l = leases_.begin(); l != leases_.end();) {
    auto cur = l++;
    if (cur->second.key.run != run) continue;
    auto s = sessions_.find(cur->second.session);
    if (s != sessions_.end()) std::erase(s->second.leases, cur->first);
    leases_.erase(cur);
  }
  runs_.erase(run);
}

// --- Sessions. ---

uint32_t Scheduler::CapOf(const Session& s) const {
  if (!s.proven) return 1;
  uint32_t population = 1;
  for (const auto& [id, run] : runs_)
    if (run.mode == RunMode::kRunning)
      population = std::max<uint32_t>(population, static_cast<uint32_t>(run.items.size()));
  return std::clamp<uint32_t>((population + 1) / 2, 1, kMaxSessionItems);
}

void Scheduler::AddCreditTo(Session& s, uint64_t n) const {
  const uint64_t cap = CapOf(s);
  const uint64_t holding = s.leases.size();
  const uint64_t room = cap > holding ? cap - holding : 0;
  // Saturating: credit past the cap is discarded, and no n wraps the sum.
  s.credit = static_cast<uint32_t>(std::min<uint64_t>(s.credit + std::min(n, room), room));
}

std::vector<ItemChange> Scheduler::Open(const std::string& session, bool proven,
                                        uint32_t announced) {
  std::vector<ItemChange> changes = Close(session);
  Session& s = sessions_[session];
  s.proven = proven;
  s.announced = std::min(announced, kMaxSessionItems);
  AddCreditTo(s, s.announced);
  return changes;
}

std::vector<ItemChange> Scheduler::Close(const std::string& session) {
  std::vector<ItemChange> changes;
  auto it = sessions_.find(session);
  if (it == sessions_.end()) return changes;
  const std::vector<uint64_t> ids = it->second.leases;
  for (uint64_t id : ids)
    if (auto c = Release(id)) changes.push_back(*c);
  sessions_.erase(session);
  return changes;
}

void Scheduler::AddCredit(const std::string& session, uint64_t n) {
  if (auto it = sessions_.find(session); it != sessions_.end()) AddCreditTo(it->second, n);
}

void Scheduler::Prove(const std::string& session) {
  auto it = sessions_.find(session);
  if (it == sessions_.end() || it->second.proven) return;
  Session& s = it->second;
  s.proven = true;
  // What it asked for at Hello, now that it holds more than one item's trust.
  const uint64_t holding = s.leases.size() + s.credit;
  if (s.announced > holding) AddCreditTo(s, s.announced - holding);
}

// --- Dispatch. ---

std::vector<Assignment> Scheduler::Dispatch(TimePoint now) {
  // Every session with credit gets work until the work or the credit runs out; sessions take
  // turns one item at a time so that no worker hoards a generation.
  std::vector<Assignment> out;
  bool progress = true;
  while (progress) {
    progress = false;
    for (auto& [id, s] : sessions_) {
      if (s.credit == 0 || s.leases.size() >= CapOf(s)) continue;
      if (DispatchOne(id, s, false, now, &out)) progress = true;
    }
  }
  return out;
}

std::vector<Assignment> Scheduler::DispatchWithBackups(TimePoint now) {
  std::vector<Assignment> out = Dispatch(now);
  for (auto& [id, s] : sessions_)
    while (s.credit > 0 && s.leases.size() < CapOf(s) && DispatchOne(id, s, true, now, &out)) {
    }
  return out;
}

bool Scheduler::DispatchOne(const std::string& id, Session& s, bool backups, TimePoint now,
                            std::vector<Assignment>* out) {
  // Fair share: runs take turns, starting after the one served last.
  std::vector<std::pair<int64_t, Run*>> order;
  for (auto& [run_id, run] : runs_)
    if (run.mode == RunMode::kRunning) order.emplace_back(run_id, &run);
  if (order.empty()) return false;
  for (size_t k = 0; k < order.size(); ++k) {
    auto [run_id, run] = order[(rr_run_ + k) % order.size()];
    while (!run->queue.empty()) {
      const uint32_t index = run->queue.front();
      run->queue.pop_front();
      Item& item = run->items[index];
      if (!item.queued) continue;
      item.queued = false;
      if (!item.open) continue;
      Grant(id, s, *run, WorkKey{run_id, run->generation, index}, false, now, out);
      rr_run_ = (rr_run_ + k + 1) % order.size();
      return true;
    }
  }
  if (!backups) return false;
  // Nothing queued anywhere: a backup copy of the oldest eligible lease.
  for (auto& [lease_id, lease] : leases_) {
    if (now - lease.dispatched < kBackupMinAge) break;  // every later lease is younger
    if (lease.session == id) continue;
    auto r = runs_.find(lease.key.run);
    if (r == runs_.end() || r->second.mode != RunMode::kRunning ||
        r->second.generation != lease.key.generation)
      continue;
    Run& run = r->second;
    const Item& item = run.items[lease.key.index];
    if (!item.open || item.live_leases >= kMaxCopies) continue;
    if (now - lease.dispatched < duration<double>(2 * run.mean_episode_seconds)) continue;
    if (HoldsIn(s, lease.key)) continue;
    Grant(id, s, run, lease.key, true, now, out);
    return true;
  }
  return false;
}

void Scheduler::Grant(const std::string& id, Session& s, Run& run, const WorkKey& key, bool backup,
                      TimePoint now, std::vector<Assignment>* out) {
  Item& item = run.items[key.index];
  // Only leases of sessions with a track record count towards kMaxAttempts: a crowd of
  // strangers that take one item each and vanish must not mark an individual failed.
  if (s.proven) ++item.attempts;
  ++item.dispatches;
  ++item.live_leases;
  const milliseconds length = LeaseLength(run.limits, s.leases.size());
  const uint64_t lease_id = next_lease_++;
  leases_[lease_id] = Lease{key, id, now, now + length};
  s.leases.push_back(lease_id);
  --s.credit;
  out->push_back(Assignment{id, key, item.dispatches, length, backup});
}

// --- Results and time. ---

bool Scheduler::HoldsIn(const Session& s, const WorkKey& key) const {
  for (uint64_t id : s.leases) {
    auto l = leases_.find(id);
    if (l != leases_.end() && l->second.key == key) return true;
  }
  return false;
}

bool Scheduler::Holds(const std::string& session, const WorkKey& key) const {
  auto it = sessions_.find(session);
  return it != sessions_.end() && HoldsIn(it->second, key);
}

void Scheduler::Complete(const WorkKey& key, double wall_seconds) {
  auto r = runs_.find(key.run);
  if (r == runs_.end() || r->second.generation != key.generation ||
      key.index >= r->second.items.size())
    return;
  Run& run = r->second;
  Item& item = run.items[key.index];
  item.open = false;
  item.queued = false;
  // Within the wall limit: one slow report must not postpone backups for good.
  const double wall = std::min(wall_seconds, run.limits.wall_limit_seconds);
  run.mean_episode_seconds =
      run.mean_episode_seconds == 0
          ? wall
          : kEwmaWeight * wall + (1 - kEwmaWeight) * run.mean_episode_seconds;
}

std::optional<ItemChange> Scheduler::EndLease(const std::string& session, const WorkKey& key,
                                              uint64_t credit_back) {
  auto it = sessions_.find(session);
  if (it == sessions_.end()) return std::nullopt;
  std::optional<ItemChange> change;
  for (uint64_t id : it->second.leases) {
    auto l = leases_.find(id);
    if (l != leases_.end() && l->second.key == key) {
      change = Release(id);
      break;
    }
  }
  // After the lease is gone, so the cap counts what the session really holds.
  AddCreditTo(it->second, credit_back);
  return change;
}

std::vector<ItemChange> Scheduler::Expire(TimePoint now, std::vector<ExpiredLease>* expired) {
  std::vector<uint64_t> ids;
  for (const auto& [id, lease] : leases_)
    if (now > lease.deadline) ids.push_back(id);
  std::vector<ItemChange> changes;
  for (uint64_t id : ids) {
    const Lease lease = leases_.at(id);
    if (expired) expired->push_back(ExpiredLease{lease.session, lease.key});
    if (auto c = Release(id)) changes.push_back(*c);
    // The item is gone from the worker's point of view too: its capacity comes back.
    AddCredit(lease.session, 1);
  }
  return changes;
}

std::optional<ItemChange> Scheduler::Release(uint64_t lease_id) {
  auto it = leases_.find(lease_id);
  if (it == leases_.end()) return std::nullopt;
  const Lease lease = it->second;
  leases_.erase(it);
  if (auto s = sessions_.find(lease.session); s != sessions_.end())
    std::erase(s->second.leases, lease_id);
  auto r = runs_.find(lease.key.run);
  if (r == runs_.end() || r->second.generation != lease.key.generation) return std::nullopt;
  Item& item = r->second.items[lease.key.index];
  if (item.live_leases > 0) --item.live_leases;
  // The last lease of an item still without result: back to the queue (or failed).
  if (item.live_leases == 0) return Requeue(lease.key.run, r->second, lease.key.index);
  return std::nullopt;
}

std::optional<ItemChange> Scheduler::Requeue(int64_t run_id, Run& run, uint32_t index) {
  Item& item = run.items[index];
  if (!item.open || item.queued || item.live_leases > 0 || run.mode == RunMode::kEnded)
    return std::nullopt;
  const WorkKey key{run_id, run.generation, index};
  if (item.attempts >= kMaxAttempts) {
    item.open = false;
    return ItemChange{key, true, item.attempts};
  }
  // To the front: it has waited longest.
  run.queue.push_front(index);
  item.queued = true;
  return ItemChange{key, false, item.attempts};
}

// --- Reading. ---

bool Scheduler::proven(const std::string& session) const {
  auto it = sessions_.find(session);
  return it != sessions_.end() && it->second.proven;
}

uint32_t Scheduler::credit(const std::string& session) const {
  auto it = sessions_.find(session);
  return it == sessions_.end() ? 0 : it->second.credit;
}

size_t Scheduler::held(const std::string& session) const {
  auto it = sessions_.find(session);
  return it == sessions_.end() ? 0 : it->second.leases.size();
}

uint32_t Scheduler::Cap(const std::string& session) const {
  auto it = sessions_.find(session);
  return it == sessions_.end() ? 0 : CapOf(it->second);
}

Scheduler::Item* Scheduler::Find(const WorkKey& key) {
  auto r = runs_.find(key.run);
  if (r == runs_.end() || r->second.generation != key.generation ||
      key.index >= r->second.items.size())
    return nullptr;
  return &r->second.items[key.index];
}

const Scheduler::Item* Scheduler::Find(const WorkKey& key) const {
  return const_cast<Scheduler*>(this)->Find(key);
}

uint32_t Scheduler::attempts(const WorkKey& key) const {
  const Item* i = Find(key);
  return i ? i->attempts : 0;
}

uint32_t Scheduler::dispatches(const WorkKey& key) const {
  const Item* i = Find(key);
  return i ? i->dispatches : 0;
}

uint32_t Scheduler::live_leases(const WorkKey& key) const {
  const Item* i = Find(key);
  return i ? i->live_leases : 0;
}

bool Scheduler::open(const WorkKey& key) const {
  const Item* i = Find(key);
  return i && i->open;
}

bool Scheduler::queued(const WorkKey& key) const {
  const Item* i = Find(key);
  return i && i->queued;
}

size_t Scheduler::queue_depth() const {
  size_t n = 0;
  for (const auto& [id, run] : runs_)
    if (run.mode == RunMode::kRunning)
      for (const Item& i : run.items) n += i.queued ? 1 : 0;
  return n;
}

double Scheduler::mean_episode_seconds(int64_t run) const {
  auto it = runs_.find(run);
  return it == runs_.end() ? 0 : it->second.mean_episode_seconds;
}

}  // namespace simloid::master
