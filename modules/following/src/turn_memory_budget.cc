#include "pmf/following/turn_memory_budget.h"

#include <algorithm>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"

namespace pmf::following {
namespace {

// How often a waiting ReserveWork asks whether its call was cancelled.
constexpr auto kCancelPoll = std::chrono::milliseconds(100);

std::string Mb(std::int64_t bytes) {
  return absl::StrCat((bytes + (1 << 20) - 1) >> 20, " MB");  // rounded up
}

}  // namespace

TurnMemoryBudget::Reservation& TurnMemoryBudget::Reservation::operator=(
    Reservation&& other) noexcept {
  if (this != &other) {
    Release();
    budget_ = std::exchange(other.budget_, nullptr);
    bytes_ = std::exchange(other.bytes_, 0);
    work_ = other.work_;
  }
  return *this;
}

void TurnMemoryBudget::Reservation::Release() {
  if (budget_ == nullptr) return;
  {
    std::lock_guard lock(budget_->mutex_);
    budget_->ReleaseLocked(*this);
  }
  budget_->changed_.notify_all();
  budget_ = nullptr;
}

void TurnMemoryBudget::ReleaseLocked(Reservation& reservation) {
  (reservation.work_ ? work_bytes_ : held_bytes_) -= reservation.bytes_;
  reservation.bytes_ = 0;
}

TurnMemoryBudget::Reservation TurnMemoryBudget::Hold() {
  Reservation held;
  held.budget_ = this;
  held.work_ = false;
  return held;
}

core::Status TurnMemoryBudget::TooLittleRoom(std::int64_t bytes) const {
  return absl::ResourceExhaustedError(absl::StrCat(
      "the target-model turns being built hold ", Mb(held_bytes_), " and this step needs ",
      Mb(bytes), " more; following.max_turn_memory_mb allows ", Mb(limit_bytes_),
      " (send smaller or fewer frames, or build fewer models at once)"));
}

core::StatusOr<TurnMemoryBudget::Reservation> TurnMemoryBudget::ReserveWork(
    std::int64_t bytes, Clock::time_point deadline, const std::function<bool()>& cancelled) {
  bytes = std::max<std::int64_t>(bytes, 0);
  std::unique_lock lock(mutex_);
  const auto ticket = queue_.insert(queue_.end(), next_ticket_++);
  auto leave = [&](core::Status status) -> core::StatusOr<Reservation> {
    queue_.erase(ticket);
    lock.unlock();
    changed_.notify_all();  // the next in line may fit now
    return status;
  };
  while (true) {
    if (held_bytes_ + bytes > limit_bytes_) return leave(TooLittleRoom(bytes));
    if (queue_.begin() == ticket && held_bytes_ + work_bytes_ + bytes <= limit_bytes_) break;
    if (cancelled && cancelled()) return leave(absl::CancelledError("the call was cancelled"));
    if (Clock::now() >= deadline) {
      return leave(absl::DeadlineExceededError(
          absl::StrCat("the deadline passed while waiting for ", Mb(bytes), " of ",
                       "following.max_turn_memory_mb (other target models are being built)")));
    }
    changed_.wait_until(lock, std::min(deadline, Clock::now() + kCancelPoll));
  }
  work_bytes_ += bytes;
  peak_bytes_ = std::max(peak_bytes_, held_bytes_ + work_bytes_);
  Reservation work;
  work.budget_ = this;
  work.bytes_ = bytes;
  work.work_ = true;
  queue_.erase(ticket);
  lock.unlock();
  changed_.notify_all();
  return work;
}

void TurnMemoryBudget::Commit(Reservation& work, Reservation& held, std::int64_t held_bytes) {
  {
    std::lock_guard lock(mutex_);
    if (work.budget_ == this) ReleaseLocked(work);
    if (held.budget_ == this) {
      held_bytes_ += held_bytes - held.bytes_;
      held.bytes_ = held_bytes;
    }
    peak_bytes_ = std::max(peak_bytes_, held_bytes_ + work_bytes_);
  }
  work.budget_ = nullptr;
  changed_.notify_all();
}

std::int64_t TurnMemoryBudget::used_bytes() const {
  std::lock_guard lock(mutex_);
  return held_bytes_ + work_bytes_;
}

std::int64_t TurnMemoryBudget::peak_bytes() const {
  std::lock_guard lock(mutex_);
  return peak_bytes_;
}

}  // namespace pmf::following
