// Bindings of the NatNet server side (natnet/stream_server.hpp) for Python drivers that stream poses they compute,
// such as the hardware-in-the-loop plant (python/snakecpp/hil.py). The client is the controller's, in C++ only.
#include "common.hpp"
#include "snakecpp/natnet/stream_server.hpp"

namespace snakecpp::python {

namespace {

natnet::Version parse_version(const std::string& v) {
  if (v == "3.0") return {3, 0};
  if (v == "3.1") return {3, 1};
  if (v == "4.0") return {4, 0};
  if (v == "4.1") return {4, 1};
  throw std::invalid_argument("version = '" + v + "' is not allowed: need '3.0', '3.1', '4.0' or '4.1'");
}

mocap::FloorPose floor_pose_of(const std::array<double, 3>& p, const char* name) {
  for (double v : p)
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(name) + " must be 3 finite numbers (x, y, yaw)");
  return {p[0], p[1], p[2]};
}

/// A server and the clock of its stream: frames are numbered and stamped from its construction on.
struct PyStreamServer {
  explicit PyStreamServer(const natnet::StreamServerOptions& o) : server(o), t0(firmware::monotonic_now()) {}
  natnet::StreamServer server;
  double t0;
  std::int32_t frame = 0;
};

}  // namespace

void bind_natnet(py::module_& parent) {
  py::module_ m = parent.def_submodule("natnet", "NatNet's server side: stream rigid-body poses as Motive does.");
  py::class_<PyStreamServer>(m, "StreamServer",
      "A NatNet server on UDP: answers connect, keep-alive and model-definition requests on its command port, and "
      "streams frames to the clients that connected (unicast) or to a multicast group (docs/natnet.md).")
      .def(py::init([](const std::string& server, int command_port, int data_port, bool multicast,
                       const std::string& multicast_group, const std::string& version,
                       const std::vector<std::pair<std::string, int>>& bodies, const std::string& application) {
             natnet::StreamServerOptions o;
             o.server = server;
             if (command_port < 0 || command_port > 65535)
               throw std::invalid_argument("command_port = " + std::to_string(command_port) + " is out of range: need 0..65535");
             if (data_port < 1 || data_port > 65535)
               throw std::invalid_argument("data_port = " + std::to_string(data_port) + " is out of range: need 1..65535");
             o.command_port = command_port;
             o.data_port = data_port;
             o.multicast = multicast;
             o.multicast_group = multicast_group;
             o.version = parse_version(version);
             for (const auto& b : bodies) o.bodies.push_back({b.first, b.second});
             if (application.empty() || application.size() > 255)
               throw std::invalid_argument("application must be 1..255 characters");
             o.application = application;
             return std::make_unique<PyStreamServer>(o); }),
           py::arg("server") = "127.0.0.1", py::arg("command_port") = 0, py::arg("data_port") = 1511,
           py::arg("multicast") = false, py::arg("multicast_group") = "239.255.42.99", py::arg("version") = "4.1",
           py::arg("bodies") = std::vector<std::pair<std::string, int>>{{"head", 1}, {"tail", 2}},
           py::arg("application") = "snakecpp natnet-serve",
           "command_port 0: any free port (read it back from command_port). bodies: (name, id) pairs.")
      .def_property_readonly("command_port", [](const PyStreamServer& s) { return s.server.command_port(); },
                             "The bound command port (the free one chosen when command_port was 0).")
      .def_property_readonly("subscribers", [](const PyStreamServer& s) { return s.server.subscribers(); },
                             "Unicast clients that get the next frame.")
      .def_property_readonly("frames_sent", [](const PyStreamServer& s) { return s.server.stats().frames_sent; },
                             "Frames sent so far (to each unicast subscriber, or once to the multicast group).")
      .def_property_readonly("connects", [](const PyStreamServer& s) { return s.server.stats().connects; },
                             "Connect requests answered (with the server info) so far.")
      .def_property_readonly("frame", [](const PyStreamServer& s) { return s.frame; }, "The last frame number sent.")
      .def("serve_commands", [](PyStreamServer& s, double seconds) {
             if (!(seconds >= 0) || seconds > 60) throw std::invalid_argument("seconds must be 0..60");
             py::gil_scoped_release r; s.server.serve_commands(seconds); },
           py::arg("seconds"), "Answers the requests that arrive within `seconds` (0: those already queued).")
      .def("send_floor_poses", [](PyStreamServer& s, const std::array<double, 3>& head, const std::array<double, 3>& tail,
                                  double age, bool valid, double height, const std::string& up_axis) {
             if (!(age >= 0) || age > 10) throw std::invalid_argument("age must be 0..10 s");
             if (!(height >= 0) || height > 10) throw std::invalid_argument("height must be 0..10 m");
             if (up_axis != "y" && up_axis != "z") throw std::invalid_argument("up_axis must be 'y' or 'z'");
             natnet::FrameOfData f;
             f.frame = ++s.frame;
             f.bodies[0] = natnet::floor_rigid_body(1, floor_pose_of(head, "head"), valid, height, up_axis);
             f.bodies[1] = natnet::floor_rigid_body(2, floor_pose_of(tail, "tail"), valid, height, up_axis);
             f.body_count = 2;
             natnet::stamp_capture(f, firmware::monotonic_now() - age, s.t0, s.server.options().clock_frequency);
             py::gil_scoped_release r;
             s.server.transmit(f); },
           py::arg("head"), py::arg("tail"), py::arg("age") = 0.0, py::arg("valid") = true, py::arg("height") = 0.05,
           py::arg("up_axis") = "y",
           "Sends one frame: rigid bodies 1 (head) and 2 (tail) at floor poses (x, y, yaw), level at `height`, "
           "captured `age` seconds ago (the stamps give the client that latency).");
}

}  // namespace snakecpp::python
