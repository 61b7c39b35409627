# The GoogleTest suite: one executable, every test registered with ctest.
file(GLOB GRIST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(grist_tests ${GRIST_TEST_SOURCES})
target_link_libraries(grist_tests PRIVATE grist_scenes yaml-cpp GTest::gtest GTest::gtest_main grist_warnings)
target_compile_definitions(grist_tests PRIVATE
  GRIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRIST_BINARY="$<TARGET_FILE:grist>")
add_dependencies(grist_tests grist)
include(GoogleTest)
# Passive OpenMP waiting: spinning threads make the 2-thread tests crawl when
# ctest -j2 runs two of them on two cores (see scenes/main.cpp).
gtest_discover_tests(grist_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT OMP_WAIT_POLICY=passive)

# Layering: only geometry/ includes FCL, libccd or assimp; only coupling/
# includes Bullet; lower layers never include upper ones.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)

# Formatting: every C++ source as clang-format makes it under .clang-format
# (scripts/check-format; --fix rewrites them).
add_test(NAME format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format)
