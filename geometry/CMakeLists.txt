# geometry: pure geometry, no particles or force laws. The only layer that may
# include FCL, libccd or assimp.
add_library(grist_geometry library_versions.cpp mesh.cpp triangle_grid.cpp sphere_mesh.cpp)
target_include_directories(grist_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grist_geometry PUBLIC Eigen3::Eigen PRIVATE fcl ccd assimp::assimp grist_warnings)
