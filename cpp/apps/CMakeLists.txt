# Thin mains over the headers. Under scikit-build-core they are installed into the
# environment's bin/ next to the `snakecpp` console script.
if(DEFINED SKBUILD_SCRIPTS_DIR)
  set(SNAKECPP_APP_DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  set(SNAKECPP_APP_DESTINATION bin)
endif()

# The emulated Dynamixel bus as a program: prints its pty path, then serves until SIGINT/SIGTERM.
add_executable(snake-dxl-emulator snake_dxl_emulator.cpp)
target_link_libraries(snake-dxl-emulator PRIVATE snakecpp Threads::Threads)
install(TARGETS snake-dxl-emulator DESTINATION ${SNAKECPP_APP_DESTINATION})

# The calibration (issue 4): Ceres fit of link length, yaw offsets and rigid body poses from a Motive take.
add_executable(snake-calibrate snake_calibrate.cpp)
target_link_libraries(snake-calibrate PRIVATE snakecpp_calib snakecpp_config)
install(TARGETS snake-calibrate DESTINATION ${SNAKECPP_APP_DESTINATION})

# The firmware-style loop (issue 3): Dynamixel bus (real or emulated), simulated head pose, safe stop.
add_executable(snake-controller snake_controller.cpp)
target_link_libraries(snake-controller PRIVATE snakecpp snakecpp_config Threads::Threads)
install(TARGETS snake-controller DESTINATION ${SNAKECPP_APP_DESTINATION})

# The NatNet stream emulator (issue 15): replays a Motive take or a log.csv as Motive streams it.
add_executable(snake-natnet-serve snake_natnet_serve.cpp)
target_link_libraries(snake-natnet-serve PRIVATE snakecpp snakecpp_config)
install(TARGETS snake-natnet-serve DESTINATION ${SNAKECPP_APP_DESTINATION})

# The bring-up tools (issue 15): scan every rate, set-id / set-baud without duplicate IDs, watch the joints with the
# torque off (and write [bus] zero_offset), jog one joint.
add_executable(snake-bringup snake_bringup.cpp)
target_link_libraries(snake-bringup PRIVATE snakecpp snakecpp_config)
install(TARGETS snake-bringup DESTINATION ${SNAKECPP_APP_DESTINATION})
