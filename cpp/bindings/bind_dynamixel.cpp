// Bindings of the Dynamixel part (snakecpp/dynamixel/*.hpp) as the submodule snakecpp._core.dynamixel:
// packet encoders, the XH430-V350-R control table, the Bus driver with its sync groups, and the emulator.
// Bus calls release the GIL while they wait on the port. Failures raise BusError (a RuntimeError) whose
// message names the servo and the fault; an alert bit alone does not raise (see Bus.last_status).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <string>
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

py::dict status_dict(const dxl::BusStatus& st) {
  py::dict d;
  d["ok"] = st.ok();
  d["fault"] = dxl::fault_name(st.fault);
  d["id"] = st.id;
  d["error"] = st.error;
  d["error_name"] = dxl::error_name(dxl::error_code(st.error));
  d["alert"] = st.alert();
  d["instruction"] = st.instruction;
  d["attempts"] = st.attempts;
  d["message"] = st.message();
  return d;
}

py::dict item_dict(const dxl::Item& it) {
  py::dict d;
  d["name"] = it.name;
  d["address"] = it.address;
  d["size"] = it.size;
  d["access"] = it.access == dxl::Access::kReadWrite ? "RW" : "R";
  d["area"] = it.area() == dxl::Area::kEeprom ? "EEPROM" : "RAM";
  d["min"] = it.min;
  d["max"] = it.max;
  d["initial"] = it.initial;
  d["signed"] = it.is_signed;
  d["unit"] = it.unit;
  return d;
}

py::dict state_dict(const dxl::ServoState& s) {
  py::dict d;
  d["id"] = s.id;
  d["present"] = s.present;
  d["torque"] = s.torque;
  d["mode"] = s.mode;
  d["hardware_error"] = s.hardware_error;
  d["watchdog_error"] = s.watchdog_error;
  d["position_rad"] = s.position_rad;
  d["velocity_rad_s"] = s.velocity_rad_s;
  d["present_position"] = s.present_position;
  d["present_velocity"] = s.present_velocity;
  d["goal_velocity"] = s.goal_velocity;
  d["goal_position"] = s.goal_position;
  d["model_number"] = s.model_number;
  d["torque_enables"] = s.torque_enables;
  return d;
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
  py::register_exception<BusErrorCxx>(m, "BusError", PyExc_RuntimeError);
  m.attr("BROADCAST_ID") = dxl::kBroadcastId;
  m.attr("MODEL_NUMBER") = dxl::xh430::kModelNumber;
  m.attr("POSITION_CENTER") = dxl::xh430::kPositionCenter;

  // ---- packets ----
  m.def("crc16", [](const py::bytes& b) { const auto v = from_bytes(b); return dxl::crc16(v.data(), v.size()); },
        py::arg("data"), "CRC-16 of Protocol 2.0 (polynomial 0x8005, initial 0).");
  m.def("ping_packet", [](int id) { std::vector<std::uint8_t> w; dxl::encode_ping(w, to_id(id)); return to_bytes(w); }, py::arg("id"));
  m.def("read_packet", [](int id, long address, long length) {
        std::vector<std::uint8_t> w; dxl::encode_read(w, to_id(id), to_u16(address, "address"), to_u16(length, "length")); return to_bytes(w); },
        py::arg("id"), py::arg("address"), py::arg("length"));
  m.def("write_packet", [](int id, long address, const py::bytes& data) {
        std::vector<std::uint8_t> w; const auto d = from_bytes(data);
        dxl::encode_write(w, to_id(id), to_u16(address, "address"), d.data(), d.size()); return to_bytes(w); },
        py::arg("id"), py::arg("address"), py::arg("data"));
  m.def("reg_write_packet", [](int id, long address, const py::bytes& data) {
        std::vector<std::uint8_t> w; const auto d = from_bytes(data);
        dxl::encode_reg_write(w, to_id(id), to_u16(address, "address"), d.data(), d.size()); return to_bytes(w); },
        py::arg("id"), py::arg("address"), py::arg("data"));
  m.def("action_packet", [](int id) { std::vector<std::uint8_t> w; dxl::encode_action(w, to_id(id)); return to_bytes(w); }, py::arg("id") = 254);
  m.def("reboot_packet", [](int id) { std::vector<std::uint8_t> w; dxl::encode_reboot(w, to_id(id)); return to_bytes(w); }, py::arg("id"));
  m.def("factory_reset_packet", [](int id, int option) {
        if (option != 0xFF && option != 1 && option != 2) throw std::invalid_argument("option = " + std::to_string(option) + " is out of range: need 0xFF, 0x01 or 0x02");
        std::vector<std::uint8_t> w; dxl::encode_factory_reset(w, to_id(id), static_cast<dxl::ResetOption>(option)); return to_bytes(w); },
        py::arg("id"), py::arg("option"));
  m.def("sync_read_packet", [](long address, long length, const std::vector<int>& ids, bool fast) {
        std::vector<std::uint8_t> w; const auto v = to_ids(ids);
        dxl::encode_sync_read(w, to_u16(address, "address"), to_u16(length, "length"), v.data(), v.size(), fast); return to_bytes(w); },
        py::arg("address"), py::arg("length"), py::arg("ids"), py::arg("fast") = false);
  m.def("fast_sync_read_packet", [](long address, long length, const std::vector<int>& ids) {
        std::vector<std::uint8_t> w; const auto v = to_ids(ids);
        dxl::encode_fast_sync_read(w, to_u16(address, "address"), to_u16(length, "length"), v.data(), v.size()); return to_bytes(w); },
        py::arg("address"), py::arg("length"), py::arg("ids"));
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
        py::arg("id"), py::arg("error"), py::arg("data") = py::bytes());
  m.def("parse", [](const py::bytes& stream) {
        const auto v = from_bytes(stream);
        dxl::Parser p(65535);
        p.push(v.data(), v.size());
        dxl::Packet pk;
        py::list out;
        while (p.next(pk)) {
          py::dict d;
          d["id"] = pk.id;
          d["instruction"] = pk.instruction;
          d["params"] = to_bytes(pk.params);
          d["wire_size"] = pk.wire_size;
          out.append(d);
        }
        return out; },
        py::arg("stream"), "Every CRC-valid packet in a byte stream, as dicts (id, instruction, params unstuffed, wire_size).");

  // ---- control table ----
  m.def("control_table", [] { py::list l; for (const auto& it : dxl::xh430::kItems) l.append(item_dict(it)); return l; },
        "The XH430-V350-R control table (ROBOTIS e-Manual): list of dicts.");
  m.def("item", [](const std::string& name) { return item_dict(dxl::xh430::item(name)); }, py::arg("name"),
        "One item by name (any case; spaces or underscores).");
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
           py::arg("return_delay") = 0.0, py::arg("status_return_level") = 2, py::arg("low_latency") = true)
      .def("close", [](PyBus& b) { b.bus.close(); })
      .def_property_readonly("port", [](PyBus& b) { return b.bus.port().path(); })
      .def_property("baud", [](PyBus& b) { return b.bus.port().baud(); }, [](PyBus& b, int baud) { b.bus.port().set_baud(baud); })
      .def_property_readonly("low_latency", [](PyBus& b) { return b.bus.port().low_latency(); })
      .def_property_readonly("latency_timer_ms", [](PyBus& b) { return b.bus.port().latency_timer_ms(); })
      .def_property_readonly("bytes_written", [](PyBus& b) { return b.bus.port().bytes_written(); })
      .def_property_readonly("bytes_read", [](PyBus& b) { return b.bus.port().bytes_read(); })
      .def_property_readonly("last_status", [](PyBus& b) { return status_dict(b.last); })
      .def_property_readonly("last_sent", [](PyBus& b) { return to_bytes(b.bus.last_sent()); })
      .def_property_readonly("stats", [](PyBus& b) {
        const auto& s = b.bus.stats();
        py::dict d;
        d["transactions"] = s.transactions; d["retries"] = s.retries; d["timeouts"] = s.timeouts;
        d["corrupt"] = s.corrupt; d["servo_errors"] = s.servo_errors; d["stale"] = s.stale;
        return d; })
      .def("ping", [](PyBus& b, int id) {
            dxl::PingInfo info; const auto i = to_id(id);
            { py::gil_scoped_release r; b.check(b.bus.ping(i, &info)); }
            py::dict d; d["id"] = info.id; d["model_number"] = info.model_number; d["firmware"] = info.firmware; return d; },
           py::arg("id"), "Ping; returns {id, model_number, firmware} or raises BusError.")
      .def("scan", [](PyBus& b, int first, int last) {
            std::vector<dxl::PingInfo> f;
            { py::gil_scoped_release r; f = b.bus.scan(to_id(first), to_id(last)); }
            py::list l; for (const auto& i : f) { py::dict d; d["id"] = i.id; d["model_number"] = i.model_number; d["firmware"] = i.firmware; l.append(d); }
            return l; },
           py::arg("first") = 0, py::arg("last") = 252, "Pings every ID in [first, last]; list of the servos found.")
      .def("broadcast_ping", [](PyBus& b, double timeout) {
            std::vector<dxl::PingInfo> f;
            { py::gil_scoped_release r; f = b.bus.broadcast_ping(timeout); }
            py::list l; for (const auto& i : f) { py::dict d; d["id"] = i.id; d["model_number"] = i.model_number; d["firmware"] = i.firmware; l.append(d); }
            return l; },
           py::arg("timeout") = 0.1)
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
            return to_bytes(out); }, py::arg("id"), py::arg("address"), py::arg("length"))
      .def("write_bytes", [](PyBus& b, int id, long address, const py::bytes& data) {
            const auto d = from_bytes(data); const auto i = to_id(id); const auto a = to_u16(address, "address");
            { py::gil_scoped_release r; b.check(b.bus.write(i, a, d.data(), static_cast<std::uint16_t>(d.size()))); } },
           py::arg("id"), py::arg("address"), py::arg("data"))
      .def("map_indirect", [](PyBus& b, int id, int first, const std::string& name) {
            const dxl::Item& it = dxl::xh430::item(name); const auto i = to_id(id);
            py::gil_scoped_release r; b.check(b.bus.map_indirect(i, first, it.address, it.size)); },
           py::arg("id"), py::arg("first"), py::arg("name"),
           "Point Indirect Address first.. (1-based) at item `name`, so Indirect Data first.. stands for it.")
      .def("reg_write", [](PyBus& b, int id, const std::string& name, long long value) {
            const dxl::Item& it = dxl::xh430::item(name); dxl::xh430::check_range(it, value);
            std::uint8_t d[4]; dxl::put_le(d, static_cast<std::uint32_t>(value), it.size); const auto i = to_id(id);
            { py::gil_scoped_release r; b.check(b.bus.reg_write(i, it.address, d, it.size)); } },
           py::arg("id"), py::arg("name"), py::arg("value"))
      .def("action", [](PyBus& b, int id) { const auto i = to_id(id); py::gil_scoped_release r; b.check(b.bus.action(i)); }, py::arg("id") = 254)
      .def("reboot", [](PyBus& b, int id) { const auto i = to_id(id); py::gil_scoped_release r; b.check(b.bus.reboot(i)); }, py::arg("id"))
      .def("factory_reset", [](PyBus& b, int id, int option) {
            if (option != 0xFF && option != 1 && option != 2) throw std::invalid_argument("option = " + std::to_string(option) + " is out of range: need 0xFF, 0x01 or 0x02");
            const auto i = to_id(id); py::gil_scoped_release r; b.check(b.bus.factory_reset(i, static_cast<dxl::ResetOption>(option))); },
           py::arg("id"), py::arg("option") = 2)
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
           py::arg("ids"), py::arg("address"), py::arg("length"), py::arg("fast") = false)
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
           py::arg("address"), py::arg("length"), py::arg("ids"), py::arg("prefer_fast") = true)
      .def("read", [](dxl::SyncReadGroup& g, PyBus& b) { py::gil_scoped_release r; b.check(g.read(b.bus)); }, py::arg("bus"))
      .def("value", [](const dxl::SyncReadGroup& g, int id, const std::string& name) {
            const auto& ids = g.ids();
            for (std::size_t k = 0; k < ids.size(); ++k) if (ids[k] == id) return g.value(k, dxl::xh430::item(name));
            throw std::invalid_argument("servo id " + std::to_string(id) + " is not in this group"); },
           py::arg("id"), py::arg("name"))
      .def_property_readonly("last_was_fast", &dxl::SyncReadGroup::last_was_fast)
      .def_property_readonly("uses_fast", &dxl::SyncReadGroup::uses_fast)
      .def_property_readonly("fallbacks", &dxl::SyncReadGroup::fallbacks);

  py::class_<dxl::SyncWriteGroup>(m, "SyncWriteGroup", "Per-cycle Sync Write of one item to many servos.")
      .def(py::init([](const std::string& name, const std::vector<int>& ids) {
             const dxl::Item& it = dxl::xh430::item(name);
             return dxl::SyncWriteGroup(it.address, it.size, to_ids(ids)); }),
           py::arg("name"), py::arg("ids"))
      .def("set", [](dxl::SyncWriteGroup& g, int id, const std::string& name, long long value) {
            const auto& ids = g.ids();
            for (std::size_t k = 0; k < ids.size(); ++k) if (ids[k] == id) return g.set(k, dxl::xh430::item(name), value);
            throw std::invalid_argument("servo id " + std::to_string(id) + " is not in this group"); },
           py::arg("id"), py::arg("name"), py::arg("value"))
      .def("write", [](dxl::SyncWriteGroup& g, PyBus& b) { py::gil_scoped_release r; b.check(g.write(b.bus)); }, py::arg("bus"));

  // ---- emulator ----
  py::class_<dxl::Emulator, std::shared_ptr<dxl::Emulator>>(m, "Emulator",
      "Emulated XH430-V350-R chain on a pseudo-terminal, served by a thread (see docs/dynamixel.md).")
      .def(py::init([](const std::vector<int>& ids, int baud, bool virtual_time, bool pace, int return_delay,
                       double max_acceleration, const std::vector<std::string>& faults, std::uint64_t seed,
                       const std::map<int, int>& models) {
             dxl::EmulatorOptions o;
             o.ids = ids;
             o.baud = baud;
             o.virtual_time = virtual_time;
             o.pace = pace;
             o.return_delay = return_delay;
             o.max_acceleration_rad_s2 = max_acceleration;
             o.faults = fault_config(faults, seed);
             o.models.assign(models.begin(), models.end());
             return std::make_shared<dxl::Emulator>(o); }),
           py::arg("ids"), py::arg("baud") = 57600, py::arg("virtual_time") = false, py::arg("pace") = true,
           py::arg("return_delay") = -1, py::arg("max_acceleration") = 0.0, py::arg("faults") = std::vector<std::string>{},
           py::arg("seed") = 1, py::arg("models") = std::map<int, int>{},
           "faults: specs like 'drop=0.1', 'late=0.05:0.03', 'vanish=5@2.0', 'overload=3@1.5'; "
           "models: {id: model number} for servos that report another model than 1040.")
      .def_property_readonly("port", &dxl::Emulator::port_path, "Device path of the pty.")
      .def_property_readonly("time", &dxl::Emulator::time)
      .def_property_readonly("virtual_time", &dxl::Emulator::virtual_time)
      .def("advance", [](dxl::Emulator& e, double dt) { py::gil_scoped_release r; e.advance(dt); }, py::arg("dt"),
           "Virtual time only: apply pending requests, then move the servos by dt seconds.")
      .def("state", [](const dxl::Emulator& e, int id) { return state_dict(e.state(id)); }, py::arg("id"))
      .def("states", [](const dxl::Emulator& e) { py::list l; for (const auto& s : e.states()) l.append(state_dict(s)); return l; })
      .def("set_position", &dxl::Emulator::set_position, py::arg("id"), py::arg("rad"))
      .def("set_absent", &dxl::Emulator::set_absent, py::arg("id"), py::arg("absent") = true)
      .def("inject_hardware_error", &dxl::Emulator::inject_hardware_error, py::arg("id"), py::arg("bits") = 0x20)
      .def("inject", [](dxl::Emulator& e, const std::string& kind, int count) { e.inject(fault_kind(kind), count); },
           py::arg("kind"), py::arg("count") = 1,
           "Apply 'drop', 'crc', 'garbage' or 'late' to the next `count` replies, or 'rxcrc' to the next instructions.")
      .def("set_faults", [](dxl::Emulator& e, const std::vector<std::string>& faults, std::uint64_t seed) { e.set_faults(fault_config(faults, seed)); },
           py::arg("faults"), py::arg("seed") = 1)
      .def_property_readonly("stats", [](const dxl::Emulator& e) {
        const auto s = e.stats();
        py::dict d;
        d["bytes_in"] = s.bytes_in; d["bytes_out"] = s.bytes_out; d["packets_in"] = s.packets_in; d["replies"] = s.replies;
        d["dropped"] = s.dropped; d["corrupted"] = s.corrupted; d["garbage"] = s.garbage; d["late"] = s.late;
        d["rx_corrupted"] = s.rx_corrupted;
        return d; })
      .def("stop", [](dxl::Emulator& e) { py::gil_scoped_release r; e.stop(); })
      .def("__enter__", [](std::shared_ptr<dxl::Emulator> e) { return e; })
      .def("__exit__", [](dxl::Emulator& e, py::object, py::object, py::object) { py::gil_scoped_release r; e.stop(); });
}

}  // namespace snakecpp::python
