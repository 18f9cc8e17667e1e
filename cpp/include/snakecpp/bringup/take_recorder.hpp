#pragma once
/// \file bringup/take_recorder.hpp
/// A calibration take recorded from the robot itself: the NatNet poses of the head and tail rigid bodies and the
/// joint readings, on one clock, written as the two files `snakecpp calibrate` reads (`snake-bringup record`).
///
/// Tutorial
/// --------
///     using namespace snakecpp;
///     const firmware::JointMap map(cfg.robot.n, cfg.bus);
///     dynamixel::Bus bus;  bus.open(cfg.bus.port, firmware::bus_options(cfg.bus));
///     bringup::TakeRecorder rec(bus, map, cfg.bus.fast_read, cfg.mocap);   // NatNet sockets
///     if (!rec.start(&stop)) return;     // servos: Ping, model, torque off; NatNet: connect, first frame
///     rec.open("take_dir");              // take_dir/take.csv and take_dir/joints.csv, header rows written
///     auto why = rec.run(30.0, 50.0, [](bringup::RecordStop&) { return false; }, [](const bringup::RecordCounts&) {});
///     rec.counts().frames;               // rows of take.csv; .joint_rows of joints.csv
///
/// The clock: the recorder's monotonic clock (firmware::monotonic_now), 0 when run() starts. A pose's time is its
/// arrival minus the frame's latency, camera mid-exposure to transmit as the server stamps it (natnet/client.hpp):
/// the time the cameras saw the bodies, on this computer's clock, short only of the network's transit. A joint
/// reading's time is the midpoint of its Sync Read's request and reply. So the two files share one clock, as
/// docs/calibration.md requires (the calibration does not estimate a time offset). A server without stamps: its
/// frames are timed at arrival, and counted (`unstamped`).
///
/// What is written: take.csv in the layout of a Motive CSV export (calib/motive_csv_writer.hpp): the bodies under
/// [mocap] head_body and tail_body with their streaming ids, poses as streamed (Motive's frame, metres, quaternions
/// X Y Z W), every in-order frame captured after the start with the cells of an untracked body blank, and the
/// stream's frame numbers from the first one recorded (a lost frame leaves a gap). joints.csv: `t, joint_1, ...,
/// joint_{2n-1}` [rad], the angles of JointWatch (the robot's convention: direction and zero_offset, as
/// snake-controller sees them). Every row is flushed as written: a recording cut short leaves two readable files.
///
/// \warning The torque is off for the whole recording (JointWatch::start) and nothing else is written to a servo:
/// the robot is moved by hand, or by whatever drives it, and nothing holds it.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "snakecpp/bringup/bringup_error.hpp"
#include "snakecpp/bringup/joint_watch.hpp"
#include "snakecpp/calib/joint_log_writer.hpp"
#include "snakecpp/calib/motive_csv_writer.hpp"
#include "snakecpp/firmware/loop_clock.hpp"
#include "snakecpp/mocap/mocap_config.hpp"
#include "snakecpp/mocap/natnet_pose.hpp"
#include "snakecpp/natnet/client.hpp"

namespace snakecpp::bringup {

/// The bounds of `snake-bringup record`'s arguments (docs/cli.md).
struct RecordLimits {
  static constexpr double kMaxDuration = 3600;  ///< --duration: 0 < S <= this [s]
  static constexpr double kMinJointRate = 1;    ///< --joint-rate: this <= HZ <= kMaxJointRate
  static constexpr double kMaxJointRate = 200;
};

/// Why a recording ended.
enum class RecordStop { kDuration, kKey, kSignal };

/// "duration", "key", "signal".
inline const char* record_stop_name(RecordStop s) {
  return s == RecordStop::kDuration ? "duration" : s == RecordStop::kKey ? "key" : "signal";
}

/// What a recording has written and lost so far.
struct RecordCounts {
  double elapsed = 0;          ///< seconds since the start of run()
  long frames = 0;             ///< rows of take.csv
  long head_untracked = 0;     ///< of them, rows with the head body blank
  long tail_untracked = 0;     ///< of them, rows with the tail body blank
  long dropped = 0;            ///< frames lost: gaps in the stream's numbering, malformed or out-of-order packets,
                               ///< times that did not increase
  long unstamped = 0;          ///< frames without the server's stamps, timed at arrival
  long joint_rows = 0;         ///< rows of joints.csv
  long failed_reads = 0;       ///< Sync Reads that failed (no row)
  long late_reads = 0;         ///< reads that started more than one period after their tick (the bus is too slow)
  double latency_mean = 0;     ///< mean pose latency of the stamped frames [s]
  double latency_max = 0;      ///< largest pose latency [s]
};

/// "t=3.0 s  take.csv 360 frames (head untracked 4, tail untracked 2, dropped 0)  joints.csv 150 rows (failed 0)".
inline std::string describe_counts(const RecordCounts& c) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "t=%.1f s  take.csv %ld frames (head untracked %ld, tail untracked %ld, dropped %ld)  joints.csv %ld "
                "rows (failed reads %ld, late %ld)",
                c.elapsed, c.frames, c.head_untracked, c.tail_untracked, c.dropped, c.joint_rows, c.failed_reads,
                c.late_reads);
  return buf;
}

/// See the file comment.
class TakeRecorder {
 public:
  /// The servos of `map` on the open `bus` and a NatNet client of [mocap] (server, local_interface, ports,
  /// multicast, head_body, tail_body). \throws BringupError (no stream) when the sockets cannot be made.
  TakeRecorder(dynamixel::Bus& bus, const firmware::JointMap& map, bool fast_read, const mocap::MocapConfig& m)
      : m_(m), watch_(bus, map, fast_read), client_(make_client(m)), q_(static_cast<std::size_t>(map.joints())) {
    client_->observe_frames([this](const natnet::FrameEvent& e) { on_frame(e); });
  }
  TakeRecorder(const TakeRecorder&) = delete;
  TakeRecorder& operator=(const TakeRecorder&) = delete;
  ~TakeRecorder() { client_.reset(); }  // the receive thread ends before the files close

  const firmware::JointMap& map() const { return watch_.map(); }

  /// The servos (Ping and model of each, then torque off: JointWatch::start), then the stream: server info, model
  /// definitions with both bodies, and one frame, each within [mocap] startup_timeout. False when `*stop` (a
  /// signal flag) was set meanwhile.
  /// \throws BringupError: refused / bus fault from the servos; no stream when the NatNet stream does not start.
  bool start(const volatile std::sig_atomic_t* stop) {
    watch_.start();
    std::string why;
    const std::string where = "[mocap] server = " + m_.server + ", command_port = " + std::to_string(m_.command_port);
    if (!client_->connect(m_.startup_timeout, stop, why)) {
      if (stop && *stop) return false;
      throw BringupError(BringupExit::kNoStream, "NatNet: " + why + " (" + where + ")");
    }
    const double t_end = firmware::monotonic_now() + m_.startup_timeout;
    while (seen_.load() == 0) {
      if (stop && *stop) return false;
      if (firmware::monotonic_now() >= t_end) {
        natnet::ClientSnapshot s;
        client_->snapshot(s);
        throw BringupError(BringupExit::kNoStream,
                           "NatNet: connected to " + where + ", but no frame arrived within [mocap] startup_timeout = " +
                               std::to_string(m_.startup_timeout) + " s (" + std::to_string(s.received) +
                               " packets" + (*s.last_reject ? std::string("; last: ") + s.last_reject : "") +
                               "): is Motive streaming, or the take playing?");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

  /// Creates `dir` (and its parents) and writes the header rows of dir/take.csv and dir/joints.csv.
  /// \throws BringupError (usage) when a file exists already (a recording is never overwritten) or cannot be made.
  void open(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw BringupError(BringupExit::kUsage, "--out " + dir + ": cannot create it: " + ec.message());
    take_path_ = (fs::path(dir) / "take.csv").string();
    joints_path_ = (fs::path(dir) / "joints.csv").string();
    for (const std::string& p : {take_path_, joints_path_})
      if (fs::exists(p))
        throw BringupError(BringupExit::kUsage, "--out " + dir + ": " + p + " exists; a recording is never overwritten "
                                                "(choose another --out or remove it)");
    take_file_.open(take_path_);
    joints_file_.open(joints_path_);
    if (!take_file_ || !joints_file_)
      throw BringupError(BringupExit::kUsage, "--out " + dir + ": cannot write " + (take_file_ ? joints_path_ : take_path_));
    take_ = std::make_unique<calib::MotiveCsvWriter>(
        take_file_, calib::MotiveBody{m_.head_body, client_->body_id(0)},
        calib::MotiveBody{m_.tail_body, client_->body_id(1)});
    joints_ = std::make_unique<calib::JointLogWriter>(joints_file_, map().joints());
  }

  /// Records until `duration` seconds have passed or `stop()` returns a reason: one Sync Read every 1 / joint_rate
  /// seconds on this thread, every frame on the client's; `progress` once a second. open() first.
  /// \throws BringupError (bus fault) when the reads fail for a second in a row (the files stay readable).
  RecordStop run(double duration, double joint_rate, const std::function<bool(RecordStop&)>& stop,
                 const std::function<void(const RecordCounts&)>& progress) {
    if (!take_ || !joints_) throw std::logic_error("TakeRecorder::run before open");
    const double period = 1.0 / joint_rate;
    const int max_failures = std::max(5, static_cast<int>(std::ceil(joint_rate)));  // about a second
    natnet::ClientSnapshot s;
    client_->snapshot(s);
    base_lost_ = static_cast<long>(s.gaps + s.malformed + s.out_of_order);
    {
      std::lock_guard<std::mutex> lock(m_take_);
      t0_ = firmware::monotonic_now();
      recording_ = true;
    }
    RecordStop why = RecordStop::kDuration;
    double next = t0_, next_progress = t0_ + 1;
    int failures = 0;
    try {
      for (;;) {
        if (stop(why)) break;
        const double now = firmware::monotonic_now();
        if (now - t0_ >= duration) {
          why = RecordStop::kDuration;
          break;
        }
        if (now >= next_progress) {
          progress(counts());
          next_progress += 1;
        }
        if (now < next) {
          sleep_s(std::min(next - now, 0.05));  // in slices: a key or a signal is seen within 50 ms
          continue;
        }
        if (now - next > period) ++late_reads_;
        next = std::max(next + period, now);  // a late read is not caught up: the rate drops instead
        read_joints();
        failures = last_read_ok_ ? 0 : failures + 1;
        if (failures >= max_failures)
          throw BringupError(BringupExit::kBusFault, "record: " + std::to_string(failures) +
                                                         " Sync Reads of the joints failed in a row (last: " +
                                                         last_failure_ + "); the files hold what came before");
      }
    } catch (...) {
      finish();
      throw;
    }
    finish();
    return why;
  }

  /// What has been written and lost (thread-safe).
  RecordCounts counts() const {
    natnet::ClientSnapshot s;
    client_->snapshot(s);
    std::lock_guard<std::mutex> lock(m_take_);
    RecordCounts c = counts_;
    c.elapsed = (recording_ ? firmware::monotonic_now() : t_end_) - t0_;
    c.joint_rows = joints_ ? joints_->rows() : 0;
    c.failed_reads = failed_reads_;
    c.late_reads = late_reads_;
    c.dropped += static_cast<long>(s.gaps + s.malformed + s.out_of_order) - base_lost_;
    const long stamped = c.frames - c.unstamped;
    c.latency_mean = stamped > 0 ? latency_sum_ / static_cast<double>(stamped) : 0;
    return c;
  }

  const std::string& take_path() const { return take_path_; }
  const std::string& joints_path() const { return joints_path_; }

 private:
  static std::unique_ptr<natnet::Client> make_client(const mocap::MocapConfig& m) {
    try {
      return std::make_unique<natnet::Client>(mocap::natnet_options(m));
    } catch (const std::runtime_error& e) {
      throw BringupError(BringupExit::kNoStream, std::string("NatNet: ") + e.what());
    }
  }

  static void sleep_s(double s) {
    if (s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(s));
  }

  /// One Sync Read, timed at the midpoint of its request and reply, and its row.
  void read_joints() {
    const double t_request = firmware::monotonic_now();
    const dynamixel::BusStatus st = watch_.read();
    const double t_reply = firmware::monotonic_now();
    last_read_ok_ = st.ok();
    if (!st.ok()) {
      ++failed_reads_;
      last_failure_ = st.message();
      return;
    }
    for (int s = 0; s < map().joints(); ++s) q_[static_cast<std::size_t>(s)] = watch_.angle(s);
    std::lock_guard<std::mutex> lock(m_take_);  // counts() reads the writer's row count
    joints_->row(0.5 * (t_request + t_reply) - t0_, q_);
  }

  /// The receive thread: one frame, one row of take.csv (while recording).
  void on_frame(const natnet::FrameEvent& e) {
    seen_.fetch_add(1);
    std::lock_guard<std::mutex> lock(m_take_);
    if (!recording_) return;
    const bool stamped = std::isfinite(e.latency);
    const double t = e.arrival - (stamped ? e.latency : 0.0) - t0_;
    if (t < 0) return;  // captured before the start
    if (first_frame_ < 0) first_frame_ = e.frame;
    mocap::MotivePose pose[2];
    for (int b = 0; b < 2; ++b) {
      for (int k = 0; k < 3; ++k) pose[b].position[k] = e.body[b].position[k];
      for (int k = 0; k < 4; ++k) pose[b].orientation[k] = e.body[b].orientation[k];
    }
    if (!take_->frame(static_cast<long>(e.frame) - first_frame_, t, e.tracked[0] ? &pose[0] : nullptr,
                      e.tracked[1] ? &pose[1] : nullptr)) {
      ++counts_.dropped;
      return;
    }
    ++counts_.frames;
    counts_.head_untracked += e.tracked[0] ? 0 : 1;
    counts_.tail_untracked += e.tracked[1] ? 0 : 1;
    if (!stamped) {
      ++counts_.unstamped;
      return;
    }
    latency_sum_ += e.latency;
    counts_.latency_max = std::max(counts_.latency_max, e.latency);
  }

  /// Ends the recording: no row after this; both files flushed.
  void finish() {
    std::lock_guard<std::mutex> lock(m_take_);
    if (recording_) t_end_ = firmware::monotonic_now();
    recording_ = false;
    take_file_.flush();
    joints_file_.flush();
  }

  mocap::MocapConfig m_;
  JointWatch watch_;
  std::unique_ptr<natnet::Client> client_;
  std::vector<double> q_;               ///< one reading, slot order
  std::string take_path_, joints_path_;
  std::ofstream take_file_, joints_file_;
  std::unique_ptr<calib::MotiveCsvWriter> take_;
  std::unique_ptr<calib::JointLogWriter> joints_;
  std::atomic<long> seen_{0};           ///< frames observed, recording or not
  mutable std::mutex m_take_;           ///< guards the writers, counts_ and the recording state
  bool recording_ = false;
  double t0_ = 0, t_end_ = 0;           ///< the recording's start and end on the monotonic clock [s]
  long first_frame_ = -1;               ///< the stream's number of the first frame recorded
  RecordCounts counts_;                 ///< the take's counters (the receive thread's)
  double latency_sum_ = 0;
  long base_lost_ = 0;                  ///< the client's lost-frame counters at the start
  std::atomic<long> failed_reads_{0}, late_reads_{0};  ///< the reading thread's
  bool last_read_ok_ = true;
  std::string last_failure_;
};

}  // namespace snakecpp::bringup
