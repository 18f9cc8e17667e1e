// Bindings of the Dynamixel part (snakecpp/dynamixel/*.hpp) as the submodule snakecpp._core.dynamixel:
// packet encoders, the XH430-V350-R control table, the Bus driver with its sync groups, and the emulator.
// Bus calls release the GIL while they wait on the port. Failures raise BusError (a RuntimeError) whose
// message names the servo and the fault; an alert bit alone does not raise (see Bus.last_status).
// Records (BusStatus, PingInfo, Item, Packet, BusStats, ServoState, EmulatorStats) are the C++ structs, bound
// read-only under their field names (Item.signed for is_signed); their enums (Fault, ErrorCode, Access, Area,
// Limit) as py::enum_. Only mappings keyed by servo ID (sync_read) stay dicts.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "snakecpp/dynamixel/driver.hpp"
#include "snakecpp/dynamixel/emulator.hpp"

namespace snakecpp::python {
namespace py = pybind11;
namespace dxl = snakecpp::dynamixel;

namespace {

py::bytes to_bytes(const std::vector<std::uint8_t>& v) { return py::bytes(reinterpret_cast<const char*>(v.data()), v.size()); }
std::vector<std::uint8_t> from_bytes(const py::bytes& b) {
  const std::string s = b;
  return std::vector<std::uint8_t>(s.begin(), s.end());
}
std::uint8_t to_id(int id, const char* what = "id") {
  if (id < 0 || id > 254 || id == 253)
    throw std::invalid_argument(std::string(what) + " = " + std::to_string(id) + " is out of range: need 0..252 or 254 (broadcast)");
  return static_cast<std::uint8_t>(id);
}
std::uint16_t to_u16(long v, const char* what) {
  if (v < 0 || v > 65535) throw std::invalid_argument(std::string(what) + " = " + std::to_string(v) + " is out of range: need 0..65535");
  return static_cast<std::uint16_t>(v);
}
std::vector<std::uint8_t> to_ids(const std::vector<int>& ids) {
  std::vector<std::uint8_t> out;
  for (int id : ids) {
    if (id < 0 || id > dxl::kMaxId) throw std::invalid_argument("servo id " + std::to_string(id) + " is out of range: need 0..252");
    out.push_back(static_cast<std::uint8_t>(id));
  }
  if (out.empty()) throw std::invalid_argument("ids is empty: need at least one servo ID");
  return out;
}

/// Python-side wrapper keeping the last status.
struct PyBus {
  dxl::Bus bus;
  dxl::BusStatus last;
  void check(const dxl::BusStatus& st);
};

/// Thrown for a failed transaction; translated to dynamixel.BusError (safe to throw without the GIL).
struct BusErrorCxx : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void PyBus::check(const dxl::BusStatus& st) {
  last = st;
  if (!st.ok()) throw BusErrorCxx(st.message());
}

/// "0x" and two hex digits, as BusStatus::message() prints bytes.
std::string hex2(unsigned v) {
  const char* hex = "0123456789ABCDEF";
  return std::string("0x") + hex[(v >> 4) & 15] + hex[v & 15];
}
/// Python's repr of a str (quoted, escaped).
std::string quoted(const char* s) { return py::repr(py::str(s)).cast<std::string>(); }
std::string quoted_bytes(const std::vector<std::uint8_t>& v) { return py::repr(to_bytes(v)).cast<std::string>(); }
/// "Enum.NAME" of a bound enum value.
template <typename E>
std::string enum_str(E e) { return py::str(py::cast(e)).cast<std::string>(); }

/// py::enum_ defines __init__(value) and the `value` property without docstrings; this puts the same constructor (the
/// member of that integer value, cast as py::enum_ casts it) and property back with them, so that help() documents
/// every public callable.
template <typename E>
void document_init(py::enum_<E>& e, const char* doc) {
  using Scalar = std::underlying_type_t<E>;
  py::delattr(e, "__init__");
  e.def(py::init([](Scalar v) { return static_cast<E>(v); }), py::arg("value"), doc);
  // The same for py::enum_'s `value` property (it replaces the generated one, also without a text).
  e.def_property_readonly("value", [](E v) { return static_cast<Scalar>(v); }, "the member's integer value");
}

/// The records (plain structs of the C++ headers) and their enums, bound read-only: a call returns a snapshot.
void bind_records(py::module_& m) {
  document_init(py::enum_<dxl::Fault>(m, "Fault", "What went wrong in a bus transaction (BusStatus.fault).")
      .value("NONE", dxl::Fault::kNone, "a valid status packet (or none was due)")
      .value("TIMEOUT", dxl::Fault::kTimeout, "no status packet before the deadline")
      .value("CORRUPT", dxl::Fault::kCorrupt, "bytes arrived but no valid packet (CRC mismatch, garbage, truncated)")
      .value("SERVO_ERROR", dxl::Fault::kServoError, "the servo answered with an error number (BusStatus.error_code)")
      .value("BAD_REPLY", dxl::Fault::kBadReply, "a valid packet of the wrong shape (e.g. a fast reply with unexpected IDs)")
      .value("PORT", dxl::Fault::kPort, "the serial port itself failed (an I/O error: the adapter unplugged, the device gone)"),
                "Fault(value): the member of integer value `value` (0 NONE .. 5 PORT, as Fault.X.value gives).");

  document_init(py::enum_<dxl::ErrorCode>(m, "ErrorCode",
                            "Error number of a status packet: bits 0..6 of its error byte (BusStatus.error_code).")
      .value("NONE", dxl::ErrorCode::kNone, "processed")
      .value("RESULT_FAIL", dxl::ErrorCode::kResultFail, "1: failed to process the instruction")
      .value("INSTRUCTION", dxl::ErrorCode::kInstruction, "2: undefined instruction, or Action without Reg Write")
      .value("CRC", dxl::ErrorCode::kCrc, "3: CRC of the instruction packet did not match")
      .value("DATA_RANGE", dxl::ErrorCode::kDataRange, "4: value outside the item's minimum/maximum")
      .value("DATA_LENGTH", dxl::ErrorCode::kDataLength, "5: data shorter than the item")
      .value("DATA_LIMIT", dxl::ErrorCode::kDataLimit, "6: value outside a limit item (e.g. Goal Velocity beyond Velocity Limit)")
      .value("ACCESS", dxl::ErrorCode::kAccess, "7: read-only / undefined address, or EEPROM while torque is on"),
                "ErrorCode(value): the member of error number `value` (0 NONE .. 7 ACCESS, the e-Manual's numbers).");

  py::class_<dxl::BusStatus>(m, "BusStatus",
      "The outcome of one bus transaction (Bus.last_status). A failed call raises BusError with `message`; an "
      "alert bit alone does not fail it (ok stays True, alert tells).")
      .def_property_readonly("ok", &dxl::BusStatus::ok, "True unless the call failed (an alert alone is not a failure).")
      .def_readonly("fault", &dxl::BusStatus::fault, "Fault: what went wrong, Fault.NONE if nothing.")
      .def_readonly("id", &dxl::BusStatus::id, "The servo concerned (the first failing one for group calls; 254 = broadcast).")
      .def_readonly("error", &dxl::BusStatus::error,
                    "Error byte of its status packet: alert bit 0x80 | error number 1..7 (0 if none).")
      .def_property_readonly("error_code", [](const dxl::BusStatus& st) { return dxl::error_code(st.error); },
                             "ErrorCode: the error number of `error` (the alert bit removed).")
      .def_property_readonly("error_name", [](const dxl::BusStatus& st) { return dxl::error_name(dxl::error_code(st.error)); },
                             "The e-Manual's name of the error number, e.g. 'Access Error'; 'no error' if none.")
      .def_property_readonly("alert", &dxl::BusStatus::alert,
                             "Whether the servo reported a hardware error (alert bit): read Hardware Error Status (70).")
      .def_property_readonly("transient", &dxl::BusStatus::transient,
                             "Whether a retry may succeed (timeout, corrupt or unexpected reply, the servo's CRC Error).")
      .def_readonly("instruction", &dxl::BusStatus::instruction, "The instruction byte sent (e.g. 0x01 Ping, 0x02 Read).")
      .def_readonly("attempts", &dxl::BusStatus::attempts, "Transmissions made (1 + retries used; 0 if nothing was sent).")
      .def_property_readonly("message", &dxl::BusStatus::message,
                             "A sentence naming the servo and the fault, as BusError says it.")
      .def("__repr__", [](const dxl::BusStatus& st) {
        return "BusStatus(fault=" + enum_str(st.fault) + ", id=" + std::to_string(st.id) + ", error=" + hex2(st.error) +
               ", instruction=" + hex2(st.instruction) + ", attempts=" + std::to_string(st.attempts) + ")"; });

  py::class_<dxl::PingInfo>(m, "PingInfo", "What a Ping returns (Bus.ping, Bus.scan, Bus.broadcast_ping).")
      .def_readonly("id", &dxl::PingInfo::id, "Servo ID.")
      .def_readonly("model_number", &dxl::PingInfo::model_number, "Model number: 1040 for the XH430-V350-R.")
      .def_readonly("firmware", &dxl::PingInfo::firmware, "Firmware version (Fast Sync Read needs 45 or later on X430).")
      .def("__repr__", [](const dxl::PingInfo& p) {
        return "PingInfo(id=" + std::to_string(p.id) + ", model_number=" + std::to_string(p.model_number) +
               ", firmware=" + std::to_string(p.firmware) + ")"; });

  document_init(py::enum_<dxl::Access>(m, "Access", "Who may write a control-table item (Item.access).")
      .value("READ", dxl::Access::kRead, "read only (R)")
      .value("READ_WRITE", dxl::Access::kReadWrite, "read and write (RW)"),
                "Access(value): the member of integer value `value` (as Access.X.value gives).");
  document_init(py::enum_<dxl::Area>(m, "Area", "Where an item lives (Item.area): EEPROM items keep their value over reboot and "
                                  "are locked while the torque is on.")
      .value("EEPROM", dxl::Area::kEeprom, "addresses 0..63")
      .value("RAM", dxl::Area::kRam, "addresses 64 and up"),
                "Area(value): the member of integer value `value` (as Area.X.value gives).");
  document_init(py::enum_<dxl::Limit>(m, "Limit", "A value check of an item that depends on other items (Data Limit Error).")
      .value("NONE", dxl::Limit::kNone, "only the static range")
      .value("VELOCITY", dxl::Limit::kVelocity, "|value| <= Velocity Limit (44)")
      .value("POSITION", dxl::Limit::kPosition, "Min Position Limit (52) <= value <= Max Position Limit (48) in position mode")
      .value("CURRENT", dxl::Limit::kCurrent, "|value| <= Current Limit (38)")
      .value("PWM", dxl::Limit::kPwm, "|value| <= PWM Limit (36)"),
                "Limit(value): the member of integer value `value` (as Limit.X.value gives).");

  py::class_<dxl::Item>(m, "Item", "One item of the XH430-V350-R control table (ROBOTIS e-Manual). Values are raw, "
                                   "in the item's `unit`.")
      .def_property_readonly("name", [](const dxl::Item& it) { return std::string(it.name); },
                             "e-Manual data name, e.g. 'Goal Position'.")
      .def_readonly("address", &dxl::Item::address, "Address of the first byte.")
      .def_readonly("size", &dxl::Item::size, "Size in bytes: 1, 2 or 4.")
      .def_readonly("access", &dxl::Item::access, "Access: READ (R) or READ_WRITE (RW).")
      .def_property_readonly("area", &dxl::Item::area, "Area: EEPROM (address < 64) or RAM.")
      .def_readonly("min", &dxl::Item::min, "Smallest valid raw value (Data Range Error below).")
      .def_readonly("max", &dxl::Item::max, "Largest valid raw value (Data Range Error above).")
      .def_readonly("initial", &dxl::Item::initial, "Factory default raw value (after Factory Reset; at power-on for RAM).")
      .def_readonly("signed", &dxl::Item::is_signed, "Whether the raw bytes are two's complement.")
      .def_readonly("limit", &dxl::Item::limit, "Limit: the check against other items (Data Limit Error), if any.")
      .def_property_readonly("unit", [](const dxl::Item& it) { return std::string(it.unit); },
                             "e-Manual unit of one raw step, e.g. '0.229 rev/min'; '' if none.")
      .def("__repr__", [](const dxl::Item& it) {
        return "Item(name=" + quoted(it.name) + ", address=" + std::to_string(it.address) + ", size=" +
               std::to_string(it.size) + ", access=" + enum_str(it.access) + ", area=" + enum_str(it.area()) +
               ", min=" + std::to_string(it.min) + ", max=" + std::to_string(it.max) + ", initial=" +
               std::to_string(it.initial) + ", signed=" + (it.is_signed ? "True" : "False") + ", limit=" +
               enum_str(it.limit) + ", unit=" + quoted(it.unit) + ")"; });

  py::class_<dxl::Packet>(m, "Packet", "One CRC-valid packet found by parse(): instruction or status packet.")
      .def_readonly("id", &dxl::Packet::id, "Packet ID (254 for broadcast instructions and fast-read replies).")
      .def_readonly("instruction", &dxl::Packet::instruction, "Instruction byte (0x55 for status packets).")
      .def_property_readonly("params", [](const dxl::Packet& p) { return to_bytes(p.params); },
                             "Parameters, unstuffed; for a status packet the error byte comes first.")
      .def_readonly("wire_size", &dxl::Packet::wire_size, "Bytes the packet took on the wire (with stuffing).")
      .def_property_readonly("is_status", &dxl::Packet::is_status, "Whether this is a status packet (instruction 0x55).")
      .def_property_readonly("error", &dxl::Packet::error, "Error byte of a status packet (0 if there is none).")
      .def_property_readonly("data", [](const dxl::Packet& p) {
            return py::bytes(reinterpret_cast<const char*>(p.data()), p.data_size()); },
          "Data bytes of a status packet (after the error byte); the parameters of any other packet.")
      .def("__repr__", [](const dxl::Packet& p) {
        return "Packet(id=" + std::to_string(p.id) + ", instruction=" + hex2(p.instruction) + ", params=" +
               quoted_bytes(p.params) + ", wire_size=" + std::to_string(p.wire_size) + ")"; });

  py::class_<dxl::BusStats>(m, "BusStats", "Counters of a Bus since it was opened (Bus.stats is a snapshot: "
                                           "diff two of them per interval).")
      .def_readonly("transactions", &dxl::BusStats::transactions, "Calls that sent something.")
      .def_readonly("retries", &dxl::BusStats::retries, "Extra transmissions.")
      .def_readonly("timeouts", &dxl::BusStats::timeouts, "Attempts that ended in a timeout.")
      .def_readonly("corrupt", &dxl::BusStats::corrupt, "Attempts that ended in a corrupt reply.")
      .def_readonly("servo_errors", &dxl::BusStats::servo_errors, "Status packets with an error number.")
      .def_readonly("stale", &dxl::BusStats::stale, "Valid status packets ignored (other ID, wrong size).")
      .def_readonly("port_errors", &dxl::BusStats::port_errors, "Calls that ended in an I/O error of the port (Fault.PORT).")
      .def("__repr__", [](const dxl::BusStats& s) {
        return "BusStats(transactions=" + std::to_string(s.transactions) + ", retries=" + std::to_string(s.retries) +
               ", timeouts=" + std::to_string(s.timeouts) + ", corrupt=" + std::to_string(s.corrupt) +
               ", servo_errors=" + std::to_string(s.servo_errors) + ", stale=" + std::to_string(s.stale) +
               ", port_errors=" + std::to_string(s.port_errors) + ")"; });

  py::class_<dxl::ServoState>(m, "ServoState", "Snapshot of one emulated servo (Emulator.state, Emulator.states).")
      .def_readonly("id", &dxl::ServoState::id, "Servo ID.")
      .def_readonly("present", &dxl::ServoState::present, "False once it has left the bus (set_absent, 'vanish').")
      .def_readonly("torque", &dxl::ServoState::torque, "Torque Enable (64).")
      .def_readonly("mode", &dxl::ServoState::mode, "Operating Mode (11): 1 velocity, 3 position, ...")
      .def_readonly("hardware_error", &dxl::ServoState::hardware_error,
                    "Hardware Error Status (70): bits, e.g. 0x20 Overload Error.")
      .def_readonly("watchdog_error", &dxl::ServoState::watchdog_error, "Whether the Bus Watchdog (98) expired.")
      .def_readonly("position_rad", &dxl::ServoState::position_rad, "Output angle in rad, 0 at position 2048.")
      .def_readonly("velocity_rad_s", &dxl::ServoState::velocity_rad_s, "Output velocity in rad/s.")
      .def_readonly("present_position", &dxl::ServoState::present_position,
                    "Present Position (132), pulses (4096 per revolution).")
      .def_readonly("present_velocity", &dxl::ServoState::present_velocity, "Present Velocity (128), 0.229 rev/min.")
      .def_readonly("goal_velocity", &dxl::ServoState::goal_velocity, "Goal Velocity (104), 0.229 rev/min.")
      .def_readonly("goal_position", &dxl::ServoState::goal_position, "Goal Position (116), pulses.")
      .def_readonly("profile_velocity", &dxl::ServoState::profile_velocity,
                    "Profile Velocity (112), 0.229 rev/min (0: the Velocity Limit).")
      .def_readonly("velocity_limit", &dxl::ServoState::velocity_limit, "Velocity Limit (44), 0.229 rev/min.")
      .def_readonly("model_number", &dxl::ServoState::model_number,
                    "The model number it reports (1040 unless Emulator(models=...)).")
      .def_readonly("torque_enables", &dxl::ServoState::torque_enables,
                    "How often its torque went from 0 to 1 since the start.")
      .def("__repr__", [](const dxl::ServoState& s) {
        return "ServoState(id=" + std::to_string(s.id) + ", present=" + (s.present ? "True" : "False") +
               ", torque=" + (s.torque ? "True" : "False") + ", mode=" + std::to_string(s.mode) +
               ", hardware_error=" + hex2(s.hardware_error) + ", watchdog_error=" +
               (s.watchdog_error ? "True" : "False") + ", position_rad=" + py::repr(py::float_(s.position_rad)).cast<std::string>() +
               ", velocity_rad_s=" + py::repr(py::float_(s.velocity_rad_s)).cast<std::string>() +
               ", present_position=" + std::to_string(s.present_position) + ", present_velocity=" +
               std::to_string(s.present_velocity) + ", goal_velocity=" + std::to_string(s.goal_velocity) +
               ", goal_position=" + std::to_string(s.goal_position) + ", model_number=" +
               std::to_string(s.model_number) + ", torque_enables=" + std::to_string(s.torque_enables) + ")"; });

  py::class_<dxl::EmulatorStats>(m, "EmulatorStats", "Counters of an Emulator since it started (Emulator.stats is "
                                                     "a snapshot). Bytes are counted at the emulator's end of the pty.")
      .def_readonly("bytes_in", &dxl::EmulatorStats::bytes_in, "Bytes received from the client.")
      .def_readonly("bytes_out", &dxl::EmulatorStats::bytes_out, "Bytes sent to the client.")
      .def_readonly("packets_in", &dxl::EmulatorStats::packets_in, "Valid instruction packets.")
      .def_readonly("replies", &dxl::EmulatorStats::replies, "Status packets sent (a fast reply counts once).")
      .def_readonly("dropped", &dxl::EmulatorStats::dropped, "Replies dropped by fault injection.")
      .def_readonly("corrupted", &dxl::EmulatorStats::corrupted, "Replies sent with a corrupted CRC.")
      .def_readonly("garbage", &dxl::EmulatorStats::garbage, "Garbage bursts sent.")
      .def_readonly("late", &dxl::EmulatorStats::late, "Replies sent late.")
      .def_readonly("rx_timeouts", &dxl::EmulatorStats::rx_timeouts,
                    "Partial packets dropped after the packet timeout of silence (a servo resynchronising).")
      .def_readonly("rx_corrupted", &dxl::EmulatorStats::rx_corrupted,
                    "Instructions treated as received with a bad CRC (answered CRC Error).")
      .def_readonly("sync_writes", &dxl::EmulatorStats::sync_writes,
                    "Sync Write instructions received (a control loop sends one per cycle).")
      .def_readonly("gate_waits", &dxl::EmulatorStats::gate_waits,
                    "Gates of gate_on_sync_write that an instruction had to wait behind.")
      .def("__repr__", [](const dxl::EmulatorStats& s) {
        return "EmulatorStats(bytes_in=" + std::to_string(s.bytes_in) + ", bytes_out=" + std::to_string(s.bytes_out) +
               ", packets_in=" + std::to_string(s.packets_in) + ", replies=" + std::to_string(s.replies) +
               ", dropped=" + std::to_string(s.dropped) + ", corrupted=" + std::to_string(s.corrupted) +
               ", garbage=" + std::to_string(s.garbage) + ", late=" + std::to_string(s.late) +
               ", rx_corrupted=" + std::to_string(s.rx_corrupted) + ", sync_writes=" + std::to_string(s.sync_writes) +
               ", gate_waits=" + std::to_string(s.gate_waits) + ")"; });
}

dxl::FaultKind fault_kind(const std::string& k) {
  if (k == "drop") return dxl::FaultKind::kDrop;
  if (k == "crc") return dxl::FaultKind::kCrc;
  if (k == "garbage") return dxl::FaultKind::kGarbage;
  if (k == "late") return dxl::FaultKind::kLate;
  if (k == "rxcrc") return dxl::FaultKind::kRxCrc;
  throw std::invalid_argument("fault kind '" + k + "' is unknown: need 'drop', 'crc', 'garbage', 'late' or 'rxcrc'");
}

dxl::FaultConfig fault_config(const std::vector<std::string>& specs, std::uint64_t seed) {
  dxl::FaultConfig f;
  f.seed = seed;
  for (const auto& s : specs) dxl::parse_fault(s, f);
  return f;
}

}  // namespace

void bind_dynamixel(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "dynamixel", "Dynamixel Protocol 2.0: packets, the XH430-V350-R control table, the bus driver, the emulated bus.");
  py::register_exception<BusErrorCxx>(m, "BusError", PyExc_RuntimeError).attr("__doc__") =
      "A failed bus transaction (a RuntimeError): the message names the servo and the fault (timeout, corrupt "
      "reply, servo error number, port I/O error); Bus.last_status holds the whole BusStatus. An alert bit alone "
      "does not raise.";
  m.attr("BROADCAST_ID") = dxl::kBroadcastId;
  m.attr("MODEL_NUMBER") = dxl::xh430::kModelNumber;
  m.attr("POSITION_CENTER") = dxl::xh430::kPositionCenter;
  bind_records(m);

  // ---- packets ----
  m.def("crc16", [](const py::bytes& b) { const auto v = from_bytes(b); return dxl::crc16(v.data(), v.size()); },
        py::arg("data"), "CRC-16 of Protocol 2.0 (polynomial 0x8005, initial 0).");
  m.def("ping_packet", [](int id) { std::vector<std::uint8_t> w; dxl::encode_ping(w, to_id(id)); return to_bytes(w); }, py::arg("id"),
        "Ping (0x01) instruction packet for servo `id` (0..252, or 254 = broadcast: every servo answers in ID "
        "order), as bytes on the wire.");
  m.def("read_packet", [](int id, long address, long length) {
        std::vector<std::uint8_t> w; dxl::encode_read(w, to_id(id), to_u16(address, "address"), to_u16(length, "length")); return to_bytes(w); },
        py::arg("id"), py::arg("address"), py::arg("length"),
        "Read (0x02) instruction packet: `length` bytes from control-table `address` (0..65535 each) of servo `id`.");
  m.def("write_packet", [](int id, long address, const py::bytes& data) {
        std::vector<std::uint8_t> w; const auto d = from_bytes(data);
        dxl::encode_write(w, to_id(id), to_u16(address, "address"), d.data(), d.size()); return to_bytes(w); },
        py::arg("id"), py::arg("address"), py::arg("data"),
        "Write (0x03) instruction packet: the bytes `data` (little-endian, as the table stores them) at `address` "
        "of servo `id`.");
  m.def("reg_write_packet", [](int id, long address, const py::bytes& data) {
        std::vector<std::uint8_t> w; const auto d = from_bytes(data);
        dxl::encode_reg_write(w, to_id(id), to_u16(address, "address"), d.data(), d.size()); return to_bytes(w); },
        py::arg("id"), py::arg("address"), py::arg("data"),
        "Reg Write (0x04) instruction packet: like write_packet, but the servo holds the write until an Action.");
  m.def("action_packet", [](int id) { std::vector<std::uint8_t> w; dxl::encode_action(w, to_id(id)); return to_bytes(w); }, py::arg("id") = 254,
        "Action (0x05) instruction packet: execute the registered writes (default: broadcast, no reply).");
  m.def("reboot_packet", [](int id) { std::vector<std::uint8_t> w; dxl::encode_reboot(w, to_id(id)); return to_bytes(w); }, py::arg("id"),
        "Reboot (0x08) instruction packet for servo `id`.");
  m.def("factory_reset_packet", [](int id, int option) {
        if (option != 0xFF && option != 1 && option != 2) throw std::invalid_argument("option = " + std::to_string(option) + " is out of range: need 0xFF, 0x01 or 0x02");
        std::vector<std::uint8_t> w; dxl::encode_factory_reset(w, to_id(id), static_cast<dxl::ResetOption>(option)); return to_bytes(w); },
        py::arg("id"), py::arg("option"),
        "Factory Reset (0x06) instruction packet; option 0xFF resets everything (ID becomes 1; ignored for the "
        "broadcast ID), 0x01 all but the ID, 0x02 all but the ID and the baud rate.");
  m.def("sync_read_packet", [](long address, long length, const std::vector<int>& ids, bool fast) {
        std::vector<std::uint8_t> w; const auto v = to_ids(ids);
        dxl::encode_sync_read(w, to_u16(address, "address"), to_u16(length, "length"), v.data(), v.size(), fast); return to_bytes(w); },
        py::arg("address"), py::arg("length"), py::arg("ids"), py::arg("fast") = false,
        "Sync Read (0x82; fast=True: Fast Sync Read, 0x8A) instruction packet, broadcast: `length` bytes at "
        "`address` from each servo of `ids` (0..252).");
  m.def("fast_sync_read_packet", [](long address, long length, const std::vector<int>& ids) {
        std::vector<std::uint8_t> w; const auto v = to_ids(ids);
        dxl::encode_fast_sync_read(w, to_u16(address, "address"), to_u16(length, "length"), v.data(), v.size()); return to_bytes(w); },
        py::arg("address"), py::arg("length"), py::arg("ids"),
        "Fast Sync Read (0x8A) instruction packet: sync_read_packet(address, length, ids, fast=True). All servos "
        "answer in one status packet with ID 254.");
  m.def("sync_write_packet", [](long address, long length, const std::vector<std::pair<int, py::bytes>>& data) {
        std::vector<std::uint8_t> w, ids, all;
        for (const auto& p : data) {
          ids.push_back(to_ids({p.first})[0]);
          const auto d = from_bytes(p.second);
          if (static_cast<long>(d.size()) != length) throw std::invalid_argument("sync_write_packet: data of servo " + std::to_string(p.first) + " has " + std::to_string(d.size()) + " bytes, need length = " + std::to_string(length));
          all.insert(all.end(), d.begin(), d.end());
        }
        dxl::encode_sync_write(w, to_u16(address, "address"), to_u16(length, "length"), ids.data(), ids.size(), all.data()); return to_bytes(w); },
        py::arg("address"), py::arg("length"), py::arg("data"), "data: list of (id, bytes of `length`).");
  m.def("bulk_read_packet", [](const std::vector<std::tuple<int, long, long>>& entries, bool fast) {
        std::vector<dxl::BulkEntry> e;
        for (const auto& t : entries) e.push_back({to_ids({std::get<0>(t)})[0], to_u16(std::get<1>(t), "address"), to_u16(std::get<2>(t), "length"), nullptr});
        std::vector<std::uint8_t> w; dxl::encode_bulk_read(w, e.data(), e.size(), fast); return to_bytes(w); },
        py::arg("entries"), py::arg("fast") = false, "entries: list of (id, address, length).");
  m.def("bulk_write_packet", [](const std::vector<std::tuple<int, long, py::bytes>>& entries) {
        std::vector<std::vector<std::uint8_t>> keep;
        std::vector<dxl::BulkEntry> e;
        for (const auto& t : entries) keep.push_back(from_bytes(std::get<2>(t)));
        for (std::size_t i = 0; i < entries.size(); ++i)
          e.push_back({to_ids({std::get<0>(entries[i])})[0], to_u16(std::get<1>(entries[i]), "address"), to_u16(static_cast<long>(keep[i].size()), "length"), keep[i].data()});
        std::vector<std::uint8_t> w; dxl::encode_bulk_write(w, e.data(), e.size()); return to_bytes(w); },
        py::arg("entries"), "entries: list of (id, address, bytes).");
  m.def("status_packet", [](int id, int error, const py::bytes& data) {
        std::vector<std::uint8_t> w; const auto d = from_bytes(data);
        dxl::encode_status(w, to_id(id), static_cast<std::uint8_t>(error & 0xFF), d.data(), d.size()); return to_bytes(w); },
        py::arg("id"), py::arg("error"), py::arg("data") = py::bytes(),
        "Status packet (0x55) as servo `id` sends it: error byte `error` (alert bit 0x80 | error number 0..7), "
        "then `data`. What the emulator and tests answer with.");
  m.def("parse", [](const py::bytes& stream) {
        const auto v = from_bytes(stream);
        dxl::Parser p(65535);
        p.push(v.data(), v.size());
        std::vector<dxl::Packet> out;
        dxl::Packet pk;
        while (p.next(pk)) out.push_back(pk);
        return out; },
        py::arg("stream"), "Every CRC-valid packet in a byte stream, in order: list of Packet (params unstuffed).");

  // ---- control table ----
  m.def("control_table", [] { return std::vector<dxl::Item>(std::begin(dxl::xh430::kItems), std::end(dxl::xh430::kItems)); },
        "The XH430-V350-R control table (ROBOTIS e-Manual): list of Item, by address.");
  m.def("item", [](const std::string& name) { return dxl::Item(dxl::xh430::item(name)); }, py::arg("name"),
        "One Item by name (any case; spaces or underscores); ValueError for an unknown name.");
  m.def("position_to_rad", &dxl::xh430::position_to_rad, py::arg("pulses"), "Raw position -> rad (0 at 2048).");
  m.def("rad_to_position", &dxl::xh430::rad_to_position, py::arg("rad"), "rad -> raw position (2048 at 0).");
  m.def("velocity_to_rad_s", &dxl::xh430::velocity_to_rad_s, py::arg("raw"), "Raw velocity (0.229 rev/min) -> rad/s.");
  m.def("rad_s_to_velocity", &dxl::xh430::rad_s_to_velocity, py::arg("rad_s"), "rad/s -> raw velocity (0.229 rev/min).");

  // ---- bus ----
  py::class_<PyBus, std::shared_ptr<PyBus>>(m, "Bus", "Master of a Dynamixel Protocol 2.0 bus on a serial port or pty.")
      .def(py::init([](const std::string& port, int baud, double latency_allowance, int retries, double return_delay,
                       int status_return_level, bool low_latency) {
             auto b = std::make_shared<PyBus>();
             dxl::BusOptions o;
             o.serial.baud = baud;
             o.serial.latency_allowance_s = latency_allowance;
             o.serial.low_latency = low_latency;
             o.retries = retries;
             o.return_delay_s = return_delay;
             o.status_return_level = status_return_level;
             b->bus.open(port, o);
             return b;
           }),
           py::arg("port"), py::arg("baud") = 57600, py::arg("latency_allowance") = 0.004, py::arg("retries") = 2,
           py::arg("return_delay") = 0.0, py::arg("status_return_level") = 2, py::arg("low_latency") = true,
           "Opens `port` (a serial device or the emulator's pty) at `baud` [bit/s], which must be the servos' Baud "
           "Rate. latency_allowance [s] (0..1) is added to every reply timeout for the OS and a USB adapter's "
           "latency timer; retries: extra attempts after a transient fault (0 = none); return_delay [s]: the "
           "servos' Return Delay Time (9), added per reply; status_return_level: the servos' Status Return Level "
           "(68): 2 all answer, 1 reads only, 0 ping only; low_latency: ask the driver for ASYNC_LOW_LATENCY (FTDI: "
           "a 1 ms latency timer).")
      .def("close", [](PyBus& b) { b.bus.close(); }, "Closes the port.")
      .def_property_readonly("port", [](PyBus& b) { return b.bus.port().path(); }, "the device path it opened")
      .def_property("baud", [](PyBus& b) { return b.bus.port().baud(); }, [](PyBus& b, int baud) { b.bus.port().set_baud(baud); },
                    "the port's baud rate [bit/s]; setting it changes the port's rate (not the servos')")
      .def_property_readonly("low_latency", [](PyBus& b) { return b.bus.port().low_latency(); },
                             "whether the driver accepted the low-latency flag (False on a pty)")
      .def_property_readonly("latency_timer_ms", [](PyBus& b) { return b.bus.port().latency_timer_ms(); },
                             "a USB-serial adapter's latency timer [ms] (sysfs), -1 if it has none (pty, UART)")
      .def_property_readonly("bytes_written", [](PyBus& b) { return b.bus.port().bytes_written(); },
                             "bytes written since open")
      .def_property_readonly("bytes_read", [](PyBus& b) { return b.bus.port().bytes_read(); }, "bytes read since open")
      .def_property_readonly("last_status", [](PyBus& b) { return b.last; },
                             "BusStatus of the last call (also of one that raised BusError).")
      .def_property_readonly("last_sent", [](PyBus& b) { return to_bytes(b.bus.last_sent()); },
                             "the last instruction packet sent, as bytes on the wire (stuffed)")
      .def_property_readonly("stats", [](PyBus& b) { return dxl::BusStats(b.bus.stats()); },
                             "BusStats: a snapshot of the counters.")
      .def("ping", [](PyBus& b, int id) {
            dxl::PingInfo info; const auto i = to_id(id);
            { py::gil_scoped_release r; b.check(b.bus.ping(i, &info)); }
            return info; },
           py::arg("id"), "Ping; returns a PingInfo (id, model_number, firmware) or raises BusError.")
      .def("scan", [](PyBus& b, int first, int last) {
            std::vector<dxl::PingInfo> f;
            { py::gil_scoped_release r; f = b.bus.scan(to_id(first), to_id(last)); }
            return f; },
           py::arg("first") = 0, py::arg("last") = 252, "Pings every ID in [first, last]; list of PingInfo of the servos found.")
      .def("broadcast_ping", [](PyBus& b, double timeout) {
            std::vector<dxl::PingInfo> f;
            { py::gil_scoped_release r; f = b.bus.broadcast_ping(timeout); }
            return f; },
           py::arg("timeout") = 0.1, "Broadcast Ping; list of PingInfo of the servos that answered within timeout s.")
      .def("read", [](PyBus& b, int id, const std::string& name) {
            const dxl::Item& it = dxl::xh430::item(name); std::int32_t v = 0; const auto i = to_id(id);
            { py::gil_scoped_release r; b.check(b.bus.read(i, it, &v)); }
            return v; },
           py::arg("id"), py::arg("name"), "Read one control-table item by name; raises BusError.")
      .def("write", [](PyBus& b, int id, const std::string& name, long long value) {
            const dxl::Item& it = dxl::xh430::item(name); const auto i = to_id(id);
            if (it.access != dxl::Access::kReadWrite) throw std::invalid_argument(std::string(it.name) + " is read-only");
            dxl::xh430::check_range(it, value);
            { py::gil_scoped_release r; b.check(b.bus.write(i, it, value)); } },
           py::arg("id"), py::arg("name"), py::arg("value"), "Write one item by name (range-checked first); raises BusError.")
      .def("read_bytes", [](PyBus& b, int id, long address, long length) {
            std::vector<std::uint8_t> out(to_u16(length, "length")); const auto i = to_id(id); const auto a = to_u16(address, "address");
            { py::gil_scoped_release r; b.check(b.bus.read(i, a, static_cast<std::uint16_t>(out.size()), out.data())); }
            return to_bytes(out); }, py::arg("id"), py::arg("address"), py::arg("length"),
           "Read `length` raw bytes at control-table `address` of servo `id` (little-endian, unchecked against the "
           "table); returns bytes or raises BusError.")
      .def("write_bytes", [](PyBus& b, int id, long address, const py::bytes& data) {
            const auto d = from_bytes(data); const auto i = to_id(id); const auto a = to_u16(address, "address");
            { py::gil_scoped_release r; b.check(b.bus.write(i, a, d.data(), static_cast<std::uint16_t>(d.size()))); } },
           py::arg("id"), py::arg("address"), py::arg("data"),
           "Write the raw bytes `data` at `address` of servo `id` (no range check: write() checks by item); "
           "raises BusError.")
      .def("map_indirect", [](PyBus& b, int id, int first, const std::string& name) {
            const dxl::Item& it = dxl::xh430::item(name); const auto i = to_id(id);
            py::gil_scoped_release r; b.check(b.bus.map_indirect(i, first, it.address, it.size)); },
           py::arg("id"), py::arg("first"), py::arg("name"),
           "Point Indirect Address first.. (1-based) at item `name`, so Indirect Data first.. stands for it.")
      .def("reg_write", [](PyBus& b, int id, const std::string& name, long long value) {
            const dxl::Item& it = dxl::xh430::item(name); dxl::xh430::check_range(it, value);
            std::uint8_t d[4]; dxl::put_le(d, static_cast<std::uint32_t>(value), it.size); const auto i = to_id(id);
            { py::gil_scoped_release r; b.check(b.bus.reg_write(i, it.address, d, it.size)); } },
           py::arg("id"), py::arg("name"), py::arg("value"),
           "Reg Write of one item by name (range-checked first): the servo holds it until action(); raises BusError.")
      .def("action", [](PyBus& b, int id) { const auto i = to_id(id); py::gil_scoped_release r; b.check(b.bus.action(i)); }, py::arg("id") = 254,
           "Action: the servos execute their registered writes (reg_write); default broadcast, which gets no reply.")
      .def("reboot", [](PyBus& b, int id) { const auto i = to_id(id); py::gil_scoped_release r; b.check(b.bus.reboot(i)); }, py::arg("id"),
           "Reboot servo `id`: clears its hardware errors; RAM items return to their defaults, torque off. The "
           "servo hears nothing while it boots (about 0.4 s).")
      .def("factory_reset", [](PyBus& b, int id, int option) {
            if (option != 0xFF && option != 1 && option != 2) throw std::invalid_argument("option = " + std::to_string(option) + " is out of range: need 0xFF, 0x01 or 0x02");
            const auto i = to_id(id); py::gil_scoped_release r; b.check(b.bus.factory_reset(i, static_cast<dxl::ResetOption>(option))); },
           py::arg("id"), py::arg("option") = 2,
           "Factory Reset of servo `id`: option 0xFF everything (ID becomes 1), 0x01 all but the ID, 0x02 (default) "
           "all but the ID and the baud rate; raises BusError.")
      .def("sync_read", [](PyBus& b, const std::vector<int>& ids, const std::string& name, bool fast) {
            const dxl::Item& it = dxl::xh430::item(name); const auto v = to_ids(ids);
            std::vector<std::uint8_t> out(v.size() * it.size);
            { py::gil_scoped_release r;
              b.check(fast ? b.bus.fast_sync_read(it.address, it.size, v.data(), v.size(), out.data())
                           : b.bus.sync_read(it.address, it.size, v.data(), v.size(), out.data())); }
            py::dict d;
            for (std::size_t k = 0; k < v.size(); ++k) d[py::int_(v[k])] = dxl::get_value(out.data() + k * it.size, it.size, it.is_signed);
            return d; },
           py::arg("ids"), py::arg("name"), py::arg("fast") = false, "Sync Read (fast=True: Fast Sync Read) of one item: {id: value}.")
      .def("sync_read_bytes", [](PyBus& b, const std::vector<int>& ids, long address, long length, bool fast) {
            const auto v = to_ids(ids); const auto a = to_u16(address, "address"); const auto n = to_u16(length, "length");
            std::vector<std::uint8_t> out(v.size() * n);
            { py::gil_scoped_release r;
              b.check(fast ? b.bus.fast_sync_read(a, n, v.data(), v.size(), out.data())
                           : b.bus.sync_read(a, n, v.data(), v.size(), out.data())); }
            py::dict d;
            for (std::size_t k = 0; k < v.size(); ++k) d[py::int_(v[k])] = py::bytes(reinterpret_cast<const char*>(out.data() + k * n), n);
            return d; },
           py::arg("ids"), py::arg("address"), py::arg("length"), py::arg("fast") = false,
           "Sync Read (fast=True: Fast Sync Read) of `length` raw bytes at `address` from every servo of `ids`: "
           "{id: bytes}; raises BusError naming a servo that did not answer.")
      .def("sync_write", [](PyBus& b, const std::string& name, const std::map<int, long long>& values) {
            const dxl::Item& it = dxl::xh430::item(name);
            std::vector<std::uint8_t> ids, data(values.size() * it.size);
            std::size_t k = 0;
            for (const auto& p : values) {
              ids.push_back(to_ids({p.first})[0]);
              dxl::xh430::check_range(it, p.second);
              dxl::put_le(data.data() + k++ * it.size, static_cast<std::uint32_t>(p.second), it.size);
            }
            if (ids.empty()) throw std::invalid_argument("sync_write: values is empty");
            py::gil_scoped_release r;
            b.check(b.bus.sync_write(it.address, it.size, ids.data(), ids.size(), data.data())); },
           py::arg("name"), py::arg("values"), "Sync Write of one item: values = {id: value}.");

  py::class_<dxl::SyncReadGroup>(m, "SyncReadGroup", "Per-cycle Fast Sync Read of a range, falling back to Sync Read.")
      .def(py::init([](long address, long length, const std::vector<int>& ids, bool prefer_fast) {
             return dxl::SyncReadGroup(to_u16(address, "address"), to_u16(length, "length"), to_ids(ids), prefer_fast); }),
           py::arg("address"), py::arg("length"), py::arg("ids"), py::arg("prefer_fast") = true,
           "A group reading `length` bytes at `address` (e.g. 128, 8: Present Velocity and Present Position) from "
           "`ids`; prefer_fast: try Fast Sync Read first. Buffers are allocated here, once.")
      .def("read", [](dxl::SyncReadGroup& g, PyBus& b) { py::gil_scoped_release r; b.check(g.read(b.bus)); }, py::arg("bus"),
           "One read on `bus`: Fast Sync Read, falling back to Sync Read when it fails (after 3 consecutive fast "
           "failures the plain read survived, fast reads are given up). Raises BusError naming the missing servo; the servos that did "
           "answer are still updated.")
      .def("value", [](const dxl::SyncReadGroup& g, int id, const std::string& name) {
            const auto& ids = g.ids();
            for (std::size_t k = 0; k < ids.size(); ++k) if (ids[k] == id) return g.value(k, dxl::xh430::item(name));
            throw std::invalid_argument("servo id " + std::to_string(id) + " is not in this group"); },
           py::arg("id"), py::arg("name"),
           "The raw value of item `name` of servo `id` from the last read (signed where the item is); ValueError "
           "for a servo not in the group or an item outside the group's range.")
      .def_property_readonly("last_was_fast", &dxl::SyncReadGroup::last_was_fast,
                             "whether the last successful read was a Fast Sync Read")
      .def_property_readonly("uses_fast", &dxl::SyncReadGroup::uses_fast, "whether fast reads are still tried")
      .def_property_readonly("fallbacks", &dxl::SyncReadGroup::fallbacks,
                             "how often a fast read failed and the plain Sync Read was used");

  py::class_<dxl::SyncWriteGroup>(m, "SyncWriteGroup", "Per-cycle Sync Write of one item to many servos.")
      .def(py::init([](const std::string& name, const std::vector<int>& ids) {
             const dxl::Item& it = dxl::xh430::item(name);
             return dxl::SyncWriteGroup(it.address, it.size, to_ids(ids)); }),
           py::arg("name"), py::arg("ids"),
           "A group writing item `name` (e.g. 'Goal Velocity') to `ids` with one Sync Write per write(); the "
           "buffer is allocated here, once.")
      .def("set", [](dxl::SyncWriteGroup& g, int id, const std::string& name, long long value) {
            const auto& ids = g.ids();
            for (std::size_t k = 0; k < ids.size(); ++k) if (ids[k] == id) return g.set(k, dxl::xh430::item(name), value);
            throw std::invalid_argument("servo id " + std::to_string(id) + " is not in this group"); },
           py::arg("id"), py::arg("name"), py::arg("value"),
           "Set servo `id`'s raw value of the group's item `name`, checked against the item's range first (a Sync "
           "Write gets no reply, so a refused value is caught only here); ValueError if out of range.")
      .def("write", [](dxl::SyncWriteGroup& g, PyBus& b) { py::gil_scoped_release r; b.check(g.write(b.bus)); }, py::arg("bus"),
           "Send the Sync Write of every servo's value on `bus` (one packet, no reply).");

  // ---- emulator ----
  py::class_<dxl::Emulator, std::shared_ptr<dxl::Emulator>>(m, "Emulator",
      "Emulated XH430-V350-R chain on a pseudo-terminal, served by a thread (see docs/dynamixel.md).")
      .def(py::init([](const std::vector<int>& ids, int baud, bool virtual_time, bool pace, int return_delay,
                       double max_acceleration, const std::vector<std::string>& faults, std::uint64_t seed,
                       const std::map<int, int>& models, const std::map<int, int>& bauds, double reboot_time) {
             dxl::EmulatorOptions o;
             o.ids = ids;
             o.baud = baud;
             o.virtual_time = virtual_time;
             o.pace = pace;
             o.return_delay = return_delay;
             o.max_acceleration_rad_s2 = max_acceleration;
             o.faults = fault_config(faults, seed);
             o.models.assign(models.begin(), models.end());
             o.bauds.assign(bauds.begin(), bauds.end());
             o.reboot_time = reboot_time;
             return std::make_shared<dxl::Emulator>(o); }),
           py::arg("ids"), py::arg("baud") = 57600, py::arg("virtual_time") = false, py::arg("pace") = true,
           py::arg("return_delay") = -1, py::arg("max_acceleration") = 0.0, py::arg("faults") = std::vector<std::string>{},
           py::arg("seed") = 1, py::arg("models") = std::map<int, int>{}, py::arg("bauds") = std::map<int, int>{},
           py::arg("reboot_time") = 0.4,
           "faults: specs like 'drop=0.1', 'late=0.05:0.03', 'vanish=5@2.0', 'overload=3@1.5', 'overheat=3@1.5', "
           "'watchdog=3@1.5'; models: {id: model number} for servos that report another model than 1040; "
           "bauds: {id: bit/s} for servos that start at another rate than baud (they answer only at theirs); "
           "reboot_time: seconds a rebooted servo hears nothing while it boots (a real one: about 0.4 s).")
      .def_property_readonly("port", &dxl::Emulator::port_path, "Device path of the pty.")
      .def_property_readonly("time", &dxl::Emulator::time,
                             "emulator time [s]: the sum of advance() steps (virtual) or the time since start (real)")
      .def_property_readonly("virtual_time", &dxl::Emulator::virtual_time,
                             "whether time is virtual (moves only with advance())")
      .def("advance", [](dxl::Emulator& e, double dt) { py::gil_scoped_release r; e.advance(dt); }, py::arg("dt"),
           "Virtual time only: apply pending requests, then move the servos by dt seconds.")
      .def("state", &dxl::Emulator::state, py::arg("id"), "ServoState of servo `id`; ValueError if there is none.")
      .def("states", &dxl::Emulator::states, "ServoState of every servo, in chain order.")
      .def("set_position", &dxl::Emulator::set_position, py::arg("id"), py::arg("rad"),
           "Place servo `id`'s output at `rad` [rad] (0 = position 2048), at rest: for setting up an initial shape.")
      .def("set_output", &dxl::Emulator::set_output, py::arg("id"), py::arg("rad"), py::arg("rad_s"),
           "Servo `id`'s output at servo angle `rad` moving at `rad_s`, as a plant outside the emulator measured it "
           "(hardware in the loop): Present Position / Velocity report it, quantised as a servo does.")
      .def("wait_sync_writes", [](dxl::Emulator& e, std::size_t seen, double timeout) {
             py::gil_scoped_release r; return e.wait_sync_writes(seen, timeout); },
           py::arg("seen"), py::arg("timeout"),
           "Waits up to `timeout` s for more than `seen` Sync Writes; returns the count (== seen on a timeout).")
      .def("gate_on_sync_write", &dxl::Emulator::gate_on_sync_write, py::arg("on") = true,
           "Lock-step: every Sync Write closes a gate; the instructions after it wait until open_gate().")
      .def("open_gate", [](dxl::Emulator& e) { py::gil_scoped_release r; e.open_gate(); },
           "Opens the gate of gate_on_sync_write and answers what waited behind it.")
      .def("set_absent", &dxl::Emulator::set_absent, py::arg("id"), py::arg("absent") = true,
           "Take servo `id` off the bus (absent=True: it answers nothing) or put it back (False).")
      .def("inject_hardware_error", &dxl::Emulator::inject_hardware_error, py::arg("id"), py::arg("bits") = 0x20,
           "Raise Hardware Error Status (70) bits on servo `id` now (default 0x20, Overload Error): its status "
           "packets carry the alert bit, and the bits Shutdown (63) selects turn the torque off, until a reboot.")
      .def("inject", [](dxl::Emulator& e, const std::string& kind, int count) { e.inject(fault_kind(kind), count); },
           py::arg("kind"), py::arg("count") = 1,
           "Apply 'drop', 'crc', 'garbage' or 'late' to the next `count` replies, or 'rxcrc' to the next instructions.")
      .def("set_faults", [](dxl::Emulator& e, const std::vector<std::string>& faults, std::uint64_t seed) { e.set_faults(fault_config(faults, seed)); },
           py::arg("faults"), py::arg("seed") = 1,
           "Replace the fault injection with `faults` (specs as the constructor's) and the random seed; ValueError "
           "for a probability outside [0, 1].")
      .def_property_readonly("stats", &dxl::Emulator::stats, "EmulatorStats: a snapshot of the counters.")
      .def("stop", [](dxl::Emulator& e) { py::gil_scoped_release r; e.stop(); },
           "Stop serving and close the pty (idempotent; leaving a `with` block does it too).")
      .def("__enter__", [](std::shared_ptr<dxl::Emulator> e) { return e; })
      .def("__exit__", [](dxl::Emulator& e, py::object, py::object, py::object) { py::gil_scoped_release r; e.stop(); });
}

}  // namespace snakecpp::python
