# C++ unit tests, one executable per area, discovered by ctest.
include(GoogleTest)
function(snakecpp_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE snakecpp GTest::gtest_main Threads::Threads)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# The planar core: model, modes, controller, config, and no allocation in the control step.
snakecpp_add_test(test_planar_model test_planar_model.cpp)
target_link_libraries(test_planar_model PRIVATE Ceres::ceres)   # ceres::Jet instantiation
snakecpp_add_test(test_modes test_modes.cpp)
snakecpp_add_test(test_lift_shape test_lift_shape.cpp)
# The set-down at a mode switch (control/set_down.hpp).
snakecpp_add_test(test_set_down test_set_down.cpp)
snakecpp_add_test(test_lift_clearance test_lift_clearance.cpp)
snakecpp_add_test(test_controller test_controller.cpp)
target_link_libraries(test_controller PRIVATE snakecpp_config)
# The selection on a stop (select_unstopped, ControlLoop's reselect_on_stop).
snakecpp_add_test(test_mode_selection test_mode_selection.cpp)
target_link_libraries(test_mode_selection PRIVATE snakecpp_config)
# The smallest eigenvalue of the Gram matrix (min s(Bt) of V_m) against Eigen's eigen-solver.
snakecpp_add_test(test_min_eigenvalue test_min_eigenvalue.cpp)
snakecpp_add_test(test_log_writer test_log_writer.cpp)
snakecpp_add_test(test_atomic_file test_atomic_file.cpp)
snakecpp_add_test(test_config test_config.cpp)
target_link_libraries(test_config PRIVATE snakecpp_config)
# The loop, the kinematic engine and the runner over both models (one typed suite; no allocation in the step).
snakecpp_add_test(test_control_loop test_control_loop.cpp)
target_link_libraries(test_control_loop PRIVATE snakecpp_config)
target_compile_definitions(test_control_loop PRIVATE SNAKECPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Joint limits: the Goldfarb-Idnani QP vs brute force, the clamped / scaled redundancy, the fast path of eq. (9)
# vs an SVD evaluation, the O(n) head velocity of the simulator.
snakecpp_add_test(test_redundancy test_redundancy.cpp)

# Dynamixel Protocol 2.0: packets, virtual servos, driver against the emulator through a real pty.
snakecpp_add_test(test_dynamixel_packet test_dynamixel_packet.cpp)
snakecpp_add_test(test_dynamixel_servo test_dynamixel_servo.cpp)
snakecpp_add_test(test_dynamixel_bus test_dynamixel_bus.cpp)
# A fuzz driver: the standalone program as a ctest of 5 s on its seed corpus fuzz_corpus/NAME (fuzz_driver.hpp), and
# with -DSNAKECPP_LIBFUZZER=ON (clang only: -DCMAKE_CXX_COMPILER=clang++) also NAME_libfuzzer, built with
# -fsanitize=fuzzer,address,undefined (scripts/fuzz.sh runs those). Arguments after the name: libraries to link.
option(SNAKECPP_LIBFUZZER "Build the fuzz drivers' NAME_libfuzzer variants with -fsanitize=fuzzer (clang)" OFF)
function(snakecpp_add_fuzz name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE snakecpp ${ARGN})
  target_compile_definitions(${name} PRIVATE SNAKECPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name} 5 1 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus/${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 60)
  if(SNAKECPP_LIBFUZZER AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${name}_libfuzzer ${name}.cpp)
    target_compile_definitions(${name}_libfuzzer PRIVATE SNAKECPP_LIBFUZZER SNAKECPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # Every report is fatal, so that libFuzzer keeps the input (UBSan would otherwise print and go on).
    target_compile_options(${name}_libfuzzer PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
    target_link_options(${name}_libfuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name}_libfuzzer PRIVATE snakecpp ${ARGN})
  endif()
endfunction()
# Fuzz driver of the packet parser: random and mutated streams for a bounded time.
snakecpp_add_fuzz(fuzz_dxl_parser)

# Calibration: Motive / joint log parsers and bad files; the Ceres fit on synthetic recordings (Jet kinematics,
# gauge, recovery within 3 sigma, coverage of sigma over seeds).
snakecpp_add_test(test_calib_io test_calib_io.cpp)
target_link_libraries(test_calib_io PRIVATE snakecpp_calib snakecpp_config)
snakecpp_add_test(test_calib_fit test_calib_fit.cpp)
target_link_libraries(test_calib_fit PRIVATE snakecpp_calib snakecpp_config)

# The 3D head-and-tail model of the appendix (eqs. 22-25): matrices vs finite differences, the planar special case,
# the controller of eq. (9) on it and the 3D kinematic simulator.
snakecpp_add_test(test_spatial_model test_spatial_model.cpp)

# The firmware loop (snake-controller): lift pattern, joint map, [bus] keys; the loop against the in-process emulator
# (tracking vs the kinematic experiment, start-up refusals, every fault ending in a retry or a safe stop).
snakecpp_add_test(test_firmware_units test_firmware_units.cpp)
target_link_libraries(test_firmware_units PRIVATE snakecpp_config)
snakecpp_add_test(test_firmware_loop test_firmware_loop.cpp)
target_link_libraries(test_firmware_loop PRIVATE snakecpp_config)
# No allocation in the firmware loop's cycle after setup (its own executable: it replaces operator new and malloc).
# It interposes malloc in front of glibc's (to count Eigen's allocations), which takes the heap away from a sanitizer's
# allocator: clang's ASan aborts at start ("CHECK failed: asan_posix.cpp:124"). So a sanitizer build
# (scripts/run_sanitizers.sh sets SNAKECPP_SANITIZER_BUILD) leaves it out; the normal build runs it.
option(SNAKECPP_SANITIZER_BUILD "The tests are built with a sanitizer: leave out those that replace malloc" OFF)
if(NOT SNAKECPP_SANITIZER_BUILD)
  snakecpp_add_test(test_firmware_alloc test_firmware_alloc.cpp)
  target_link_libraries(test_firmware_alloc PRIVATE snakecpp_config)
endif()
# The UDP head pose source (SNKP datagrams): the checks, and the source on a localhost socket.
snakecpp_add_test(test_firmware_mocap test_firmware_mocap.cpp)
snakecpp_add_test(test_dynamixel_alloc test_dynamixel_alloc.cpp)
snakecpp_add_test(test_spatial_control test_spatial_control.cpp)
target_link_libraries(test_spatial_control PRIVATE snakecpp_config)
target_compile_definitions(test_spatial_control PRIVATE SNAKECPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# NatNet: frame, model-definition and server-info readers against hand-built packets of every version, forged
# and truncated packets, the writer read back, the client against the stream server on localhost.
snakecpp_add_test(test_natnet test_natnet.cpp)
# Fuzz driver of the NatNet readers (every version): written packets, mutated, and noise.
snakecpp_add_fuzz(fuzz_natnet_parser)
# Fuzz drivers of the other readers of outside data: the SNKP pose datagram, a config text through the whole schema,
# the Motive CSV export and the joint log of the calibration.
snakecpp_add_fuzz(fuzz_udp_pose)
snakecpp_add_fuzz(fuzz_config snakecpp_config)
snakecpp_add_fuzz(fuzz_motive_csv snakecpp_config)
snakecpp_add_fuzz(fuzz_joint_log snakecpp_config)

# The bring-up tools (snake-bringup): the zero_offset edit of a config, the offsets of a straight robot, the scan
# lines; scan, set-id and set-baud against the emulator (servos at two rates) through a real pty.
snakecpp_add_test(test_bringup test_bringup.cpp)
target_link_libraries(test_bringup PRIVATE snakecpp_config)

# The readers of outside data, the bus, the log, the config and the pose source with their fuzz drivers: what
# scripts/run_sanitizers.sh quick builds under ASan+UBSan (one target, so that a parallel build builds them in
# parallel).
add_custom_target(snakecpp_hostile_input_tests)
# The calibration readers are here through their fuzz drivers (fuzz_motive_csv, fuzz_joint_log), not test_calib_io:
# that one compiles Ceres' solver, half of this set's build time on two cores, for tests of the fit.
add_dependencies(snakecpp_hostile_input_tests test_dynamixel_packet test_dynamixel_bus test_natnet test_config
                 test_log_writer test_firmware_mocap fuzz_dxl_parser fuzz_natnet_parser fuzz_udp_pose fuzz_config
                 fuzz_motive_csv fuzz_joint_log)
