cmake_minimum_required(VERSION 3.22)
project(dltsync VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DLTSYNC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DLTSYNC_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DLTSYNC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DLTSYNC_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 warns falsely that "literal" + std::string may overlap in memcpy
# (-Wrestrict, GCC bug 105329, fixed in 13): off there, on elsewhere.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(DLTSYNC_SANITIZE OR DLTSYNC_FUZZ)
  # Any report is an error: UBSan does not carry on past one.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DLTSYNC_FUZZ)
  # Coverage feedback from every library the fuzz targets reach.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# One place for the version string that provenance records carry.
add_compile_definitions(DLTSYNC_VERSION="${PROJECT_VERSION}")

# dltsync_publish_headers(TARGET PATH): TARGET's headers (its source folder)
# are seen, by it and by whatever links it, as PATH/..., through a folder of
# the build tree that holds them alone. So a target sees only the headers of
# what it links, and an include across the layers does not compile.
function(dltsync_publish_headers target path)
  set(root ${PROJECT_BINARY_DIR}/include/${target})
  get_filename_component(parent ${root}/${path} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${root}/${path} SYMBOLIC)
  target_include_directories(${target} PUBLIC ${root})
endfunction()

add_subdirectory(src/dltsync)
add_subdirectory(pipeline)

if(DLTSYNC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DLTSYNC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(DLTSYNC_FUZZ)
  add_subdirectory(fuzz)
endif()
