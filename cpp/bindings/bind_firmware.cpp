// Bindings of the firmware's joint map (firmware/joint_map.hpp): which servo drives which joint, in which sense
// and from which zero, for Python tools that stand on the bus side of snake-controller (the HIL plant).
#include "common.hpp"
#include "snakecpp/firmware/joint_map.hpp"
#include "snakecpp/io/config/config.hpp"

namespace snakecpp::python {

void bind_firmware(py::module_& parent) {
  using firmware::JointMap;
  py::module_ m = parent.def_submodule("firmware", "The robot's servos as snake-controller maps them ([bus]).");
  py::class_<JointMap>(m, "JointMap", "Joint angles <-> servo units of a config's [bus] (docs/firmware.md).")
      .def(py::init([](const config::Config& c) {
             if (c.is_spatial()) throw std::invalid_argument("JointMap: a 3D ([spatial]) config has no [bus] chain");
             return JointMap(c.robot.n, c.bus); }),
           py::arg("config"))
      .def_property_readonly("n", &JointMap::n)
      .def_property_readonly("joints", &JointMap::joints, "2n - 1")
      .def_property_readonly("ids", [](const JointMap& j) { return std::vector<int>(j.ids().begin(), j.ids().end()); },
                             "Servo IDs in slot order (slot s = joint s + 1).")
      .def_static("yaw_index", &JointMap::yaw_index, py::arg("i"), "Slot of yaw joint phi_i.")
      .def_static("pitch_index", &JointMap::pitch_index, py::arg("i"), "Slot of the pitch joint of wheel i.")
      .def("direction", [](const JointMap& j, int s) { return j.direction(s); }, py::arg("slot"))
      .def("zero_offset", [](const JointMap& j, int s) { return j.zero_offset(s); }, py::arg("slot"))
      .def("servo_angle", &JointMap::servo_angle, py::arg("slot"), py::arg("rad"),
           "The servo angle [rad] (0 at raw 2048) that puts the slot's joint at `rad`.")
      .def("angle", &JointMap::angle, py::arg("slot"), py::arg("raw"), "Joint angle [rad] from a raw position.");
}

}  // namespace snakecpp::python
