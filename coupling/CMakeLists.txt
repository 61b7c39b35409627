# coupling: the Bullet bridge. The only layer that includes Bullet.
add_library(grist_coupling rigid_world.cpp simulation.cpp)
target_include_directories(grist_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grist_coupling PUBLIC grist_engine PRIVATE PkgConfig::BULLET grist_warnings)
