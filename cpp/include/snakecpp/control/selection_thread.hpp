#pragma once
/// \file control/selection_thread.hpp
/// The mode selection in a thread of its own (`[control] selection = "thread"`), so that a control cycle never
/// waits for it: eq. (17) over 80 candidates takes up to a few ms, and the predictive selection of eq. (19) over a
/// 2 s horizon about 0.3 s, many periods of a 200 Hz bus cycle.
///
/// Tutorial
/// --------
///     SelectionThread<PlanarModeld> worker(std::move(workspace), modes, target);   // starts the thread
///     if (worker.post(job)) { ... }                 // in the cycle: never blocks; false while a job runs
///     if (const SelectionResult* r = worker.ready()) { use(*r); worker.release(); }  // in a later cycle
///     worker.wait();                                 // a simulation in virtual time waits for it instead
///
/// The hand-over is one slot and one atomic word, with no lock, no allocation and no system call on the cycle's
/// side: the cycle writes the job and stores `posted` (release); the worker takes it (acquire), runs it on its own
/// workspace (control/selection_job.hpp), writes the result and stores `done` (release); the cycle reads the result
/// after seeing `done` (acquire) and stores `idle`. Each side touches the slot only while the word says it owns it,
/// so neither a lock nor a sequence counter is needed. The worker looks at the word every `kPollPeriodNs` (1 ms)
/// rather than sleeping on a semaphore: waking a sleeping thread is a futex call of several microseconds, which
/// showed in the cycle's 99.9th percentile (one cycle in 400 posts a job at 200 Hz), while a job that starts up to
/// 1 ms late costs nothing against t_sigma. The worker runs under SCHED_OTHER whatever the thread that created it
/// runs under, so that a SCHED_FIFO cycle always preempts it.
///
/// The worker holds its own copies of the candidates and the target, so the thread shares nothing with its owner
/// but the slot.
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "snakecpp/control/selection_job.hpp"

namespace snakecpp {

/// What the selection thread did (controller.json "selection").
struct SelectionThreadStats {
  long jobs = 0;                ///< jobs run
  double max_wall = 0;          ///< the longest job, taken to done [s]
  double total_wall = 0;        ///< all jobs [s]
  double max_cpu = 0;           ///< the most thread-CPU time a job took [s]
  double total_cpu = 0;         ///< thread-CPU time of all jobs [s]
};

/// The selection thread; see the file comment.
template <class Model>
class SelectionThread {
 public:
  using Traits = ModelTraits<Model>;
  using Job = SelectionJob<typename Traits::State>;

  /// Starts the thread over its own `workspace`, `modes` and `target`. \throws std::system_error if it cannot.
  SelectionThread(SelectionWorkspace<Model> workspace, std::vector<Grounded> modes, typename Traits::Target target)
      : ws_(std::move(workspace)), modes_(std::move(modes)), target_(std::move(target)) {
    thread_ = std::thread([this] { serve(); });
  }
  SelectionThread(const SelectionThread&) = delete;
  SelectionThread& operator=(const SelectionThread&) = delete;
  /// Lets a running job finish, then ends the thread.
  ~SelectionThread() {
    quit_.store(true, std::memory_order_release);
    if (thread_.joinable()) thread_.join();
  }

  /// Hands `job` to the thread; false (nothing done) while the slot holds a job or an unread result.
  /// Never blocks, never allocates, makes no system call.
  bool post(const Job& job) {
    if (slot_.load(std::memory_order_acquire) != kIdle) return false;
    job_ = job;
    slot_.store(kPosted, std::memory_order_release);
    return true;
  }

  /// The result of the posted job once it is done (else nullptr); it stays there until release().
  const SelectionResult* ready() const {
    return slot_.load(std::memory_order_acquire) == kDone ? &result_ : nullptr;
  }

  /// Frees the slot after its result was read.
  void release() { slot_.store(kIdle, std::memory_order_release); }

  /// Whether the slot is free for a job.
  bool idle() const { return slot_.load(std::memory_order_acquire) == kIdle; }

  /// Blocks until the posted job is done (returns at once if none is posted). For virtual time, and for reading
  /// the workspace at the end; a real-time cycle never calls it.
  void wait() const {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [&] { return slot_.load(std::memory_order_acquire) != kPosted; });
  }

  /// The worker's workspace (its filter's counters); read it only when no job runs (after wait()).
  const SelectionWorkspace<Model>& workspace() const { return ws_; }

  /// What the thread did; read it only when no job runs (after wait()).
  const SelectionThreadStats& stats() const { return stats_; }

 private:
  enum : int { kIdle = 0, kPosted = 1, kDone = 2 };
  static constexpr long kPollPeriodNs = 1000000;  ///< how often an idle worker looks at the slot (1 ms)

  static double now(clockid_t clock) {
    timespec ts{};
    ::clock_gettime(clock, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }

  void serve() {
    // Below the cycle whatever it runs under: a selection must never preempt a SCHED_FIFO control cycle.
    sched_param normal{};
    normal.sched_priority = 0;
    ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &normal);
    const timespec poll{0, kPollPeriodNs};
    for (;;) {
      if (quit_.load(std::memory_order_acquire)) return;
      if (slot_.load(std::memory_order_acquire) != kPosted) {
        ::nanosleep(&poll, nullptr);  // an EINTR only shortens one look
        continue;
      }
      const double wall0 = now(CLOCK_MONOTONIC), cpu0 = now(CLOCK_THREAD_CPUTIME_ID);
      result_ = ws_.run(job_, modes_, target_);
      const double wall = now(CLOCK_MONOTONIC) - wall0, cpu = now(CLOCK_THREAD_CPUTIME_ID) - cpu0;
      ++stats_.jobs;
      stats_.max_wall = std::max(stats_.max_wall, wall);
      stats_.total_wall += wall;
      stats_.max_cpu = std::max(stats_.max_cpu, cpu);
      stats_.total_cpu += cpu;
      {
        // Only a waiter (virtual time) sleeps on the condition; the store under the lock cannot be missed by it.
        std::lock_guard<std::mutex> lock(m_);
        slot_.store(kDone, std::memory_order_release);
      }
      cv_.notify_all();
    }
  }

  SelectionWorkspace<Model> ws_;
  std::vector<Grounded> modes_;
  typename Traits::Target target_;
  Job job_;                        ///< the slot's job: the cycle's while idle, the worker's while posted
  SelectionResult result_;         ///< the slot's result: the worker's while posted, the cycle's while done
  std::atomic<int> slot_{kIdle};   ///< who owns the slot
  std::atomic<bool> quit_{false};
  mutable std::mutex m_;               ///< for wait() only
  mutable std::condition_variable cv_; ///< for wait() only
  SelectionThreadStats stats_;
  std::thread thread_;             ///< last: starts after everything it uses
};

}  // namespace snakecpp
