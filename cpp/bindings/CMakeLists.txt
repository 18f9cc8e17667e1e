# snakecpp._core: the library's Python module, one source file per part of the library.
# snakecpp._bench: the C++ side of bench/bench_core.py (timings), kept out of the library's API.
find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

python_add_library(_core MODULE
  module.cpp
  bind_model.cpp
  bind_config.cpp
  bind_control.cpp
  bind_dynamixel.cpp
  bind_calib.cpp
  bind_spatial.cpp
  bind_firmware.cpp
  bind_natnet.cpp
  WITH_SOABI)
target_link_libraries(_core PRIVATE snakecpp snakecpp_config pybind11::headers)
target_link_libraries(_core PRIVATE snakecpp_calib)   # bind_calib.cpp: Ceres
target_compile_definitions(_core PRIVATE SNAKECPP_VERSION="${PROJECT_VERSION}")
install(TARGETS _core DESTINATION snakecpp)
# snakecpp.__commit__: the commit of the sources, recorded at every build (not at configure time), because the build
# directory outlives commits and an incremental rebuild must not keep an old hash.
add_custom_target(snakecpp_commit ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/_commit.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/record_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/_commit.txt
  COMMENT "Recording the source commit")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_commit.txt DESTINATION snakecpp)

python_add_library(_bench MODULE bench_module.cpp WITH_SOABI)
target_link_libraries(_bench PRIVATE snakecpp snakecpp_config pybind11::headers)
install(TARGETS _bench DESTINATION snakecpp)
