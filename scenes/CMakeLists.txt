# scenes: scene-file loader and validator, output writers, the run loop and
# the `grist` command; the scene catalogue lives in catalogue/.
file(GLOB GRIST_SCENES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM GRIST_SCENES_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(grist_scenes ${GRIST_SCENES_SOURCES})
target_include_directories(grist_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grist_scenes PUBLIC grist_coupling PRIVATE yaml-cpp grist_warnings)
target_compile_definitions(grist_scenes PRIVATE GRIST_VERSION="${PROJECT_VERSION}")

add_executable(grist main.cpp)
target_link_libraries(grist PRIVATE grist_scenes grist_warnings)
target_compile_definitions(grist PRIVATE GRIST_VERSION="${PROJECT_VERSION}")
set_target_properties(grist PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
