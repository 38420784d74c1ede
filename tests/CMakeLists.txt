find_package(GTest REQUIRED)
include(GoogleTest)

# fdemcl_test(NAME LABEL SOURCES...): one GoogleTest executable, its tests labelled for ctest -L.
function(fdemcl_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fdemcl_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE FDEMCL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FDEMCL_BINARY="$<TARGET_FILE:fdemcl>")
  add_dependencies(${name} fdemcl)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT
                       "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache" DISCOVERY_TIMEOUT 60)
endfunction()

fdemcl_test(test_scene unit test_scene.cpp)
fdemcl_test(test_output unit test_output.cpp)
fdemcl_test(test_kernels kernel test_kernels.cpp)
fdemcl_test(test_joints kernel test_joints.cpp)
fdemcl_test(test_contact_kernel kernel test_contact_kernel.cpp)
fdemcl_test(test_device kernel test_device.cpp)
fdemcl_test(test_cli unit test_cli.cpp)
fdemcl_test(test_stable_step unit test_stable_step.cpp)
fdemcl_test(test_topology unit test_topology.cpp)
fdemcl_test(test_adjacency unit test_adjacency.cpp)
fdemcl_test(test_chamber unit test_chamber.cpp)
fdemcl_test(test_contact_physics unit test_contact_physics.cpp)
fdemcl_test(test_broad_phase unit test_broad_phase.cpp)
fdemcl_test(test_overlap validation test_overlap.cpp)
fdemcl_test(test_fragments unit test_fragments.cpp)
fdemcl_test(test_bar_wave validation test_bar_wave.cpp)
fdemcl_test(test_bounded_run validation test_bounded_run.cpp)
fdemcl_test(test_contact validation test_contact.cpp)
fdemcl_test(test_blast validation test_blast.cpp)
fdemcl_test(test_pwave_joint validation test_pwave_joint.cpp)
fdemcl_test(test_bench unit test_bench.cpp)
fdemcl_test(test_docs unit test_docs.cpp)
fdemcl_test(test_joint_sets unit test_joint_sets.cpp)
fdemcl_test(test_joint_set_mesh validation test_joint_set_mesh.cpp)
fdemcl_test(test_rock_mass unit test_rock_mass.cpp)
fdemcl_test(test_fracture_origin validation test_fracture_origin.cpp)
fdemcl_test(test_jointed_bar validation test_jointed_bar.cpp)
fdemcl_test(test_checkpoint validation test_checkpoint.cpp)

# clang compiles the kernels for other vendors' targets (test_portability.cpp); without one the
# test skips and says so. -DFDEMCL_CLANG=... picks another.
find_program(FDEMCL_CLANG NAMES clang-15 clang-14 clang DOC "clang for the kernel portability test")
fdemcl_test(test_portability kernel test_portability.cpp)
target_compile_definitions(test_portability
                           PRIVATE FDEMCL_CLANG="$<$<BOOL:${FDEMCL_CLANG}>:${FDEMCL_CLANG}>")
