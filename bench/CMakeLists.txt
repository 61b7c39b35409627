# Benchmarks are mostly scripts around the grist command (bench/dense_bed,
# bench/vs_liggghts). The micro-benchmarks below are programs: built with
# the project, never registered with ctest (their numbers depend on the
# machine); run them by hand, e.g. build/bench/mesh_micro.

# Sphere-mesh contact and triangle-grid queries on the catalogue meshes.
add_executable(mesh_micro mesh_micro.cpp)
target_link_libraries(mesh_micro PRIVATE grist_geometry grist_warnings)
target_compile_definitions(mesh_micro PRIVATE GRIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Speed against error of every normal contact law (docs/accuracy.md).
add_executable(law_accuracy law_accuracy.cpp)
target_link_libraries(law_accuracy PRIVATE grist_engine grist_warnings)
