// The server-wide memory budget of the target-model turns being built
// (following.max_turn_memory_mb): every concurrent CreateTargetModel charges
// it, so together they stay within one stated bound however many there are.
//
// Two kinds of reservation. Held: what a call's TurnBuilder keeps until the
// call ends (features, kept crops); it only changes by Commit. Work: what
// one step allocates and frees again (a decoded frame, SIFT's scale space
// while its features are extracted, a threshold curve's simulation).
// ReserveWork waits, first come first served, for other calls' work to end
// (a step is ~1 s of CPU), and fails at once with RESOURCE_EXHAUSTED naming
// the key when the step could not fit even then: what the turns being
// built hold leaves too little room. So calls queue for the expensive steps
// instead of failing by the timing of their neighbours, and only the
// memory that grows with the turns refuses calls. No waiter waits on a held
// reservation, so no two calls wait on each other.
//
// Thread-safe. Reservations must not outlive their budget.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <mutex>

#include "pmf/core/status.h"

namespace pmf::following {

class TurnMemoryBudget {
 public:
  class Reservation {
   public:
    Reservation() = default;  // empty: holds nothing
    Reservation(Reservation&& other) noexcept { *this = std::move(other); }
    Reservation& operator=(Reservation&& other) noexcept;
    Reservation(const Reservation&) = delete;
    Reservation& operator=(const Reservation&) = delete;
    ~Reservation() { Release(); }

    std::int64_t bytes() const { return bytes_; }  // [byte]
    void Release();                                // gives its bytes back; idempotent

   private:
    friend class TurnMemoryBudget;
    TurnMemoryBudget* budget_ = nullptr;
    std::int64_t bytes_ = 0;
    bool work_ = false;
  };

  using Clock = std::chrono::steady_clock;

  explicit TurnMemoryBudget(std::int64_t limit_bytes) : limit_bytes_(limit_bytes) {}
  TurnMemoryBudget(const TurnMemoryBudget&) = delete;
  TurnMemoryBudget& operator=(const TurnMemoryBudget&) = delete;

  // A held reservation of 0 bytes, for one call's turn.
  Reservation Hold();
  // `bytes` of work, after the work reserved before it (FIFO) has made room.
  // RESOURCE_EXHAUSTED naming following.max_turn_memory_mb at once (or as
  // soon as held memory grows so) when held memory + `bytes` exceed the
  // limit; DEADLINE_EXCEEDED at `deadline`; CANCELLED when `cancelled`
  // (polled every 100 ms; may be empty) says so.
  core::StatusOr<Reservation> ReserveWork(std::int64_t bytes, Clock::time_point deadline,
                                          const std::function<bool()>& cancelled = {});
  // The step `work` paid for is done and the turn now holds `held_bytes`:
  // `held` becomes that and `work` is released, in one step, so the total
  // never rises while the memory changes hands. `held_bytes` may exceed what
  // `work` freed (an estimate was low): it is counted all the same, since the
  // memory exists, and the next ReserveWork fails when that leaves no room.
  void Commit(Reservation& work, Reservation& held, std::int64_t held_bytes);

  std::int64_t limit_bytes() const { return limit_bytes_; }
  std::int64_t used_bytes() const;  // held + work now
  std::int64_t peak_bytes() const;  // most used_bytes ever

 private:
  void ReleaseLocked(Reservation& reservation);
  core::Status TooLittleRoom(std::int64_t bytes) const;  // mutex_ held

  const std::int64_t limit_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t held_bytes_ = 0;     // guarded by mutex_
  std::int64_t work_bytes_ = 0;     // guarded by mutex_
  std::int64_t peak_bytes_ = 0;     // guarded by mutex_
  std::list<std::uint64_t> queue_;  // waiting tickets, first come first; guarded by mutex_
  std::uint64_t next_ticket_ = 0;   // guarded by mutex_
};

}  // namespace pmf::following
