# Kernels are embedded into the library at build time (STYLE 4).
file(GLOB kernel_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/kernels/*.cl
     ${PROJECT_SOURCE_DIR}/kernels/*.h)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DKERNEL_DIR=${PROJECT_SOURCE_DIR}/kernels -DOUTPUT=${embedded} -P
          ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${kernel_files} ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding kernels/")

# The git commit, for the version a checkpoint records: looked up at every build.
set(build_info ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(fdemcl_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${build_info} -P
          ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${build_info}
  COMMENT "Looking up the git commit")

add_library(fdemcl_core STATIC
  scene.cpp scene_keys.cpp scene_overrides.cpp toml_reader.cpp history.cpp
  mesh.cpp joint_sets.cpp joint_set_mesh.cpp joint_preload.cpp mesh_adjacency.cpp model.cpp model_loads.cpp stable_step.cpp device.cpp topology.cpp
  fragments.cpp rock_mass.cpp chamber.cpp blast.cpp frame_writer.cpp contact.cpp
  solver.cpp phase.cpp device_model.cpp element_update.cpp joint_phase.cpp contact_phase.cpp
  gas_phase.cpp boundary_loads.cpp fused_forces.cpp overlap_check.cpp diagnostics.cpp snapshots.cpp progress.cpp run_summary.cpp
  atomic_file.cpp output_folder.cpp output_estimate.cpp checkpoint.cpp hdf5_file.cpp json.cpp histories.cpp vtk_frames.cpp state_file.cpp output.cpp
  bench.cpp bench_scenes.cpp bench_traffic.cpp
  ${embedded} ${build_info})
add_dependencies(fdemcl_core fdemcl_build_info)
target_include_directories(fdemcl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_compile_options(fdemcl_core PUBLIC -Wall -Wextra)
target_link_libraries(fdemcl_core PUBLIC OpenCL::OpenCL Eigen3::Eigen HDF5::HDF5
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML Gmsh::Gmsh tomlplusplus::tomlplusplus fmt::fmt
  nlohmann_json::nlohmann_json)

add_executable(fdemcl main.cpp)
target_link_libraries(fdemcl PRIVATE fdemcl_core CLI11::CLI11)
