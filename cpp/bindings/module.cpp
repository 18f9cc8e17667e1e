// snakecpp._core: the C++ core as a Python module. One binding file per part of the library;
// the pure-Python package `snakecpp` re-exports what users need.
#include <pybind11/pybind11.h>

namespace snakecpp::python {
void bind_model(pybind11::module_& m);
void bind_control(pybind11::module_& m);
void bind_config(pybind11::module_& m);
void bind_dynamixel(pybind11::module_& m);
void bind_calib(pybind11::module_& m);
void bind_spatial(pybind11::module_& m);
void bind_firmware(pybind11::module_& m);
void bind_natnet(pybind11::module_& m);
}  // namespace snakecpp::python

PYBIND11_MODULE(_core, m) {
  m.doc() = "snakecpp C++ core: planar and 3D models, modes, controller, loop, engines, config, Dynamixel, calibration";
  m.attr("__version__") = SNAKECPP_VERSION;
  // Created first: bind_config binds the 3D gains into it (they are a [control] member), bind_spatial the rest.
  m.def_submodule("spatial", "The 3D head-and-tail model of the appendix (eqs. 22-25).");
  snakecpp::python::bind_model(m);
  snakecpp::python::bind_config(m);
  snakecpp::python::bind_control(m);
  snakecpp::python::bind_dynamixel(m);  // submodule snakecpp._core.dynamixel
  snakecpp::python::bind_calib(m);      // submodule snakecpp._core.calib
  snakecpp::python::bind_spatial(m);    // submodule snakecpp._core.spatial
  snakecpp::python::bind_firmware(m);   // submodule snakecpp._core.firmware
  snakecpp::python::bind_natnet(m);     // submodule snakecpp._core.natnet
}
