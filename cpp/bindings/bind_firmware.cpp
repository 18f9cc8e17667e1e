// Bindings of the firmware's joint map (firmware/joint_map.hpp): which servo drives which joint, in which sense
// and from which zero, for Python tools that stand on the bus side of snake-controller (the HIL plant).
#include "common.hpp"
#include "snakecpp/firmware/joint_map.hpp"
#include "snakecpp/io/config/config.hpp"

namespace snakecpp::python {

namespace {
/// JointMap::direction and zero_offset index unchecked (the firmware calls them with its own slots); from Python a
/// wrong slot must be an IndexError, not a read past the vector.
int checked_slot(const firmware::JointMap& j, int s) {
  if (s < 0 || s >= j.joints())
    throw py::index_error("slot " + std::to_string(s) + " is out of range: need 0 <= slot < " +
                          std::to_string(j.joints()));
  return s;
}
}  // namespace

void bind_firmware(py::module_& parent) {
  using firmware::JointMap;
  py::module_ m = parent.def_submodule("firmware", "The robot's servos as snake-controller maps them ([bus]).");
  py::class_<JointMap>(m, "JointMap", "Joint angles <-> servo units of a config's [bus] (docs/firmware.md).")
      .def(py::init([](const config::Config& c) {
             if (c.is_spatial()) throw std::invalid_argument("JointMap: a 3D ([spatial]) config has no [bus] chain");
             return JointMap(c.robot.n, c.bus); }),
           py::arg("config"),
           "The map of a planar config's [bus]: ids, direction and zero_offset, 2n - 1 entries each (slot s = joint "
           "s + 1; yaw phi_i is slot 2i, the pitch joint of wheel i slot 2i + 1). Raises ValueError for a 3D config.")
      .def_property_readonly("n", &JointMap::n, "number of wheels n")
      .def_property_readonly("joints", &JointMap::joints, "2n - 1")
      .def_property_readonly("ids", [](const JointMap& j) { return std::vector<int>(j.ids().begin(), j.ids().end()); },
                             "Servo IDs in slot order (slot s = joint s + 1).")
      .def_static("yaw_index", &JointMap::yaw_index, py::arg("i"), "Slot of yaw joint phi_i.")
      .def_static("pitch_index", &JointMap::pitch_index, py::arg("i"), "Slot of the pitch joint of wheel i.")
      .def("direction", [](const JointMap& j, int s) { return j.direction(checked_slot(j, s)); }, py::arg("slot"),
           "+1 or -1: the sense of the slot's servo (joint angle = direction * (servo angle - zero_offset)).")
      .def("zero_offset", [](const JointMap& j, int s) { return j.zero_offset(checked_slot(j, s)); },
           py::arg("slot"), "The slot's zero offset [rad]: the servo angle (0 at raw 2048) at joint angle 0.")
      .def("servo_angle", [](const JointMap& j, int s, double rad) { return j.servo_angle(checked_slot(j, s), rad); },
           py::arg("slot"), py::arg("rad"),
           "The servo angle [rad] (0 at raw 2048) that puts the slot's joint at `rad`.")
      .def("angle", [](const JointMap& j, int s, std::int32_t raw) { return j.angle(checked_slot(j, s), raw); },
           py::arg("slot"), py::arg("raw"), "Joint angle [rad] from a raw Present Position (4096 per turn, 2048 = servo angle 0).");
}

}  // namespace snakecpp::python
