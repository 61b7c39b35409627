# engine: the DEM itself (particles, materials, contact laws, neighbour search,
# walls, integrator, time-step rules, particle factories). Uses geometry only.
add_library(grist_engine
  particles.cpp materials.cpp walls.cpp system.cpp timestep.cpp factories.cpp motion.cpp wear.cpp bonds.cpp
  heat.cpp contact_dispatch_pairs.cpp contact_dispatch_walls.cpp contact_dispatch_meshes.cpp
  simd_kernels.cpp simd_kernels_laws_0.cpp simd_kernels_laws_1.cpp
  simd_kernels_laws_2.cpp simd_kernels_laws_3.cpp simd_kernels_laws_4.cpp simd_kernels_laws_5.cpp)
target_include_directories(grist_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grist_engine PUBLIC grist_geometry OpenMP::OpenMP_CXX PRIVATE grist_warnings)
