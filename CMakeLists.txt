cmake_minimum_required(VERSION 3.20)
project(vtm VERSION 0.1.0 LANGUAGES CXX)

# Options default to ON only when vtm is the top-level project, so a parent
# project that add_subdirectory()s vtm gets just the library.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(VTM_TOP_LEVEL ON)
else()
  set(VTM_TOP_LEVEL OFF)
endif()
option(VTM_BUILD_TESTS "Build vtm's tests (need doctest, CGAL, GMP, MPFR)" ${VTM_TOP_LEVEL})
option(VTM_BUILD_EXAMPLES "Build the vtm command-line program" ${VTM_TOP_LEVEL})
option(VTM_BUILD_BENCH "Build vtm's benchmarks (need CGAL, GMP, MPFR)" ${VTM_TOP_LEVEL})

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_package(Threads REQUIRED)

file(GLOB VTM_DELAUNAY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/delaunay/*.cpp)
add_library(vtm vtm.cpp ${VTM_DELAUNAY_SOURCES})
add_library(vtm::vtm ALIAS vtm)
target_compile_features(vtm PUBLIC cxx_std_17)
# The exact predicates need IEEE double evaluation: no contraction into
# fused multiply-adds, no fast-math. PRIVATE: vtm's own sources only.
target_compile_options(vtm PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-ffp-contract=off -fno-fast-math>
  $<$<CXX_COMPILER_ID:MSVC>:/fp:precise>)
target_include_directories(vtm PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/vtm>)
target_include_directories(vtm PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(vtm PUBLIC Eigen3::Eigen Threads::Threads)

install(TARGETS vtm EXPORT vtmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES vtm.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vtm)
install(DIRECTORY delaunay/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vtm/delaunay
        FILES_MATCHING PATTERN "*.h")
install(EXPORT vtmTargets NAMESPACE vtm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vtm)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/vtmConfig.cmake.in
  ${PROJECT_BINARY_DIR}/vtmConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vtm)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vtmConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vtmConfig.cmake ${PROJECT_BINARY_DIR}/vtmConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vtm)

# The pictures (SVG, PNG: histograms, cutaways, sizing slices) are no part
# of the engine: the CLI and the tests link them.
if(VTM_BUILD_EXAMPLES OR VTM_BUILD_TESTS)
  file(GLOB VTM_PICTURES_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/pictures/*.cpp)
  add_library(vtm_pictures STATIC ${VTM_PICTURES_SOURCES})
  target_link_libraries(vtm_pictures PUBLIC vtm::vtm)
  target_include_directories(vtm_pictures PRIVATE ${NANOFLANN_INCLUDE_DIR})
endif()

if(VTM_BUILD_EXAMPLES)
  file(GLOB VTM_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/cli/*.cpp)
  add_executable(vtm_cli ${VTM_CLI_SOURCES})
  set_target_properties(vtm_cli PROPERTIES OUTPUT_NAME vtm)
  target_link_libraries(vtm_cli PRIVATE vtm_pictures vtm::vtm)
  install(TARGETS vtm_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  add_executable(mesh_sphere examples/api/mesh_sphere.cpp)
  target_link_libraries(mesh_sphere PRIVATE vtm::vtm)
endif()

if(VTM_BUILD_TESTS OR VTM_BUILD_BENCH)
  find_library(GMPXX_LIBRARY gmpxx REQUIRED)
  find_library(GMP_LIBRARY gmp REQUIRED)
  find_library(MPFR_LIBRARY mpfr REQUIRED)
  set(VTM_PEER_LIBS ${GMPXX_LIBRARY} ${GMP_LIBRARY} ${MPFR_LIBRARY})
endif()

if(VTM_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_library(vtm_test_main OBJECT tests/test_main.cpp)
  target_link_libraries(vtm_test_main PRIVATE doctest::doctest)
  file(GLOB VTM_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/test_*.cpp)
  list(FILTER VTM_TEST_SOURCES EXCLUDE REGEX "test_main\\.cpp$")
  foreach(src ${VTM_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src} $<TARGET_OBJECTS:vtm_test_main>)
    target_link_libraries(${name} PRIVATE vtm_pictures vtm::vtm doctest::doctest ${VTM_PEER_LIBS})
    target_include_directories(${name} PRIVATE ${NANOFLANN_INCLUDE_DIR})
    add_test(NAME ${name} COMMAND ${name})
    if(VTM_BUILD_EXAMPLES)
      set_tests_properties(${name} PROPERTIES ENVIRONMENT "VTM_BIN=$<TARGET_FILE:vtm_cli>")
    endif()
  endforeach()
endif()

if(VTM_BUILD_BENCH)
  file(GLOB VTM_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(src ${VTM_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE vtm::vtm ${VTM_PEER_LIBS})
  endforeach()
endif()
