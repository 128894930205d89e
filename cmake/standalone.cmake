# The standalone build of microdistort: plain CMake against an installed OpenCV 4.6 (Debian's
# libopencv-dev), with the same sources and target names as in-tree (opencv_microdistort,
# opencv_test_microdistort, opencv_perf_microdistort, example_microdistort_<sample>). Included by
# the top-level CMakeLists.txt after project(); paths are relative to PROJECT_SOURCE_DIR.
# OpenCV's own build provides here: the dispatcher of the SIMD variants (md_add_dispatch_variant),
# OpenCV's warning flags (md_setup_target), and the test and perf frameworks, for which
# test/ts_compat.hpp and perf/perf_compat.hpp stand in over plain GoogleTest.

option(BUILD_SHARED_LIBS "Build opencv_microdistort as a shared library (as in-tree)" ON)
option(MD_BUILD_TESTS "Build the accuracy tests (needs GoogleTest)" ON)
option(MD_BUILD_PERF_TESTS "Build the perf tests on the ts_perf shim (needs GoogleTest)" ON)
option(MD_BUILD_EXAMPLES "Build the samples (needs imgcodecs and videoio)" ON)
option(MD_WARNINGS_AS_ERRORS "Turn compiler warnings in our targets into errors" OFF)
option(MD_ENABLE_SANITIZERS "Build our targets with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MD_USE_CCACHE "Compile through ccache when it is installed" ON)
option(MD_BUILD_FUZZERS "Build the libFuzzer targets of fuzz/ (Clang; implies MD_ENABLE_SANITIZERS)" OFF)
set(MD_PERF_SMOKE_FILTER "-*FitAutomatic*/1:*FitAutomatic*/2" CACHE STRING
    "gtest filter of the perf smoke run (CTest opencv_sanity_microdistort)")

# The fuzzers need libFuzzer, which only Clang ships; they run on the sanitizer build, so that a
# memory error or UB report is a finding like a crash (scripts/run_fuzz.sh builds them).
if(MD_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "microdistort: MD_BUILD_FUZZERS needs Clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure a fresh build tree with CXX=clang++ (scripts/run_fuzz.sh uses clang++-14)")
  endif()
  set(MD_ENABLE_SANITIZERS ON)   # for the whole tree (build type, tests, consumer flags), not in the cache
endif()

get_property(md_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(NOT md_multi_config AND NOT CMAKE_BUILD_TYPE)
  if(MD_ENABLE_SANITIZERS)
    set(CMAKE_BUILD_TYPE Debug CACHE STRING "Build type" FORCE)
  else()
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

# OpenCV 4.6 builds its modules as C++11; so do we, so that C++14-isms fail here and not in-tree.
if(NOT DEFINED CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 11)
endif()
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(MD_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(MD_CCACHE_PROGRAM ccache)
  if(MD_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${MD_CCACHE_PROGRAM}")
  endif()
endif()

include(GNUInstallDirs)
# OpenCV's layout: binaries in bin/, libraries in lib/ of the build tree.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc calib3d OPTIONAL_COMPONENTS imgcodecs videoio highgui)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# OpenCV's GCC/Clang warning set (cmake/OpenCVCompilerOptions.cmake in opencv), plus the switches
# of the options above; applied to every target we build, never to imported ones.
set(md_warning_flags
  -W -Wall -Wreturn-type -Wnon-virtual-dtor -Wmissing-declarations -Wundef -Winit-self
  -Wpointer-arith -Wshadow -Wsign-promo -Wuninitialized -Wsuggest-override)
# Sanitizers: fatal on the first UB report too; -O1 (the sanitizers' recommended level) on top of the
# Debug build because Eigen at -O0 makes each fit test take minutes.
set(md_sanitizer_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1)

function(md_setup_target target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE ${md_warning_flags})
    if(MD_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
    if(MD_ENABLE_SANITIZERS)
      target_compile_options(${target} PRIVATE ${md_sanitizer_flags})
      if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
        # GCC's manual: sanitizers raise false -Wmaybe-uninitialized (here in libstdc++'s std::regex);
        # the Release build keeps checking that warning.
        target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
      endif()
      target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    endif()
    if(MD_BUILD_FUZZERS)
      # Coverage instrumentation without libFuzzer's main: it guides the fuzzer through our code.
      target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
    endif()
  endif()
endfunction()

# ---- library ----
file(GLOB_RECURSE md_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*.cpp")  # as OpenCV globs
# src/<name>.<isa>.cpp are variants of a dispatched file: compiled below, with their flags.
list(FILTER md_sources EXCLUDE REGEX "\\.(avx2|avx512_skx)\\.cpp$")
file(GLOB_RECURSE md_internal_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*.hpp")
file(GLOB md_public_headers CONFIGURE_DEPENDS
  "${PROJECT_SOURCE_DIR}/include/opencv2/*.hpp"
  "${PROJECT_SOURCE_DIR}/include/opencv2/microdistort/*.hpp")
if(NOT md_sources)
  message(FATAL_ERROR "microdistort: no src/*.cpp found in ${PROJECT_SOURCE_DIR}/src")
endif()

add_library(opencv_microdistort ${md_sources} ${md_internal_headers} ${md_public_headers})
add_library(microdistort::microdistort ALIAS opencv_microdistort)
target_include_directories(opencv_microdistort PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/opencv4>")
target_link_libraries(opencv_microdistort
  PUBLIC opencv_core opencv_imgproc opencv_calib3d
  PRIVATE Eigen3::Eigen)
target_compile_definitions(opencv_microdistort PRIVATE CVAPI_EXPORTS)
set_target_properties(opencv_microdistort PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME microdistort)
md_setup_target(opencv_microdistort)

# The dispatched kernels once more for AVX2 + FMA and for AVX-512 (SKX), the best one chosen at
# run time (cv::checkHardwareSupport), as ocv_add_dispatched_file does in-tree: an installed OpenCV
# has no dispatcher for us, and its headers take the instruction set from the CV_<isa> macros.
option(MD_DISPATCH_SIMD "Standalone x86-64: also compile the map, point and fitting kernels for AVX2 and AVX-512 (run-time dispatch)" ON)
set(md_dispatched_files batch_eval map_compute dense_products)
# md_add_dispatch_variant(<ISA> <compiler flags> <CV_ feature macros>): <name>.<isa>.cpp for each
# dispatched file, which includes src/<name>.<isa>.cpp where that exists (as in-tree) and
# src/<name>.simd.hpp otherwise.
function(md_add_dispatch_variant isa flags features)
  string(TOLOWER "${isa}" lower)
  set(header "#define CV_CPU_DISPATCH_MODE ${isa}
#define CV_CPU_OPTIMIZATION_NAMESPACE opt_${isa}
#define CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN namespace opt_${isa} {
#define CV_CPU_OPTIMIZATION_NAMESPACE_END }
")
  foreach(feature IN LISTS features)
    string(APPEND header "#define CV_${feature} 1\n")
  endforeach()
  foreach(name IN LISTS md_dispatched_files)
    set(source "${CMAKE_CURRENT_BINARY_DIR}/${name}.${lower}.cpp")
    set(override "${PROJECT_SOURCE_DIR}/src/${name}.${lower}.cpp")
    set(text "// Generated by CMakeLists.txt: the ${isa} variant of src/${name}.simd.hpp (standalone build).\n${header}")
    if(EXISTS "${override}")
      string(APPEND text "#include \"${override}\"\n")
    else()
      string(APPEND text "#include \"${PROJECT_SOURCE_DIR}/src/precomp.hpp\"
#include \"${PROJECT_SOURCE_DIR}/src/${name}.simd.hpp\"
")
    endif()
    file(WRITE "${source}.in" "${text}")
    configure_file("${source}.in" "${source}" COPYONLY)   # rewritten only on change
    target_sources(opencv_microdistort PRIVATE "${source}")
    set_source_files_properties("${source}" PROPERTIES COMPILE_OPTIONS "${flags}")
  endforeach()
  target_compile_definitions(opencv_microdistort PRIVATE MD_DISPATCH_${isa}=1)
endfunction()
if(MD_DISPATCH_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$"
   AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(md_avx2_features SSE3 SSSE3 SSE4_1 SSE4_2 POPCNT AVX FMA3 AVX2)
  set(md_avx2_flags -mavx2 -mfma -mf16c -mpopcnt)
  md_add_dispatch_variant(AVX2 "${md_avx2_flags}" "${md_avx2_features}")
  set(md_avx512_flags ${md_avx2_flags} -mavx512f -mavx512cd -mavx512vl -mavx512bw -mavx512dq)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12's own avx512fintrin.h trips -Wmaybe-uninitialized (optimised) and -Wuninitialized
    # (-O1 with the sanitizers) on its _mm512_undefined_* idiom (GCC bug 105593, fixed in 13):
    # not our code, and -Werror would stop the build.
    list(APPEND md_avx512_flags -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
  md_add_dispatch_variant(AVX512_SKX "${md_avx512_flags}"
    "${md_avx2_features};AVX_512F;AVX_512CD;AVX_512VL;AVX_512BW;AVX_512DQ;AVX512_SKX")
endif()

# ---- tests (CTest) ----
include(CTest)   # BUILD_TESTING, ON by default
set(md_test_data_dir "${PROJECT_SOURCE_DIR}/test/data")

if(BUILD_TESTING AND (MD_BUILD_TESTS OR MD_BUILD_PERF_TESTS))
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# ---- test support: truths, renderer, anchors and the frame-free error (test/support) ----
# One gtest-free library shared by the tests and the benchmarks; in-tree it is compiled into the
# test binary with the rest of test/.
set(md_support_dir "${PROJECT_SOURCE_DIR}/test/support")
if(EXISTS "${md_support_dir}")
  file(GLOB md_support_sources CONFIGURE_DEPENDS "${md_support_dir}/*.cpp" "${md_support_dir}/*.hpp")
  add_library(microdistort_test_support STATIC ${md_support_sources})
  target_include_directories(microdistort_test_support PUBLIC "${PROJECT_SOURCE_DIR}/test")
  target_link_libraries(microdistort_test_support PUBLIC opencv_microdistort opencv_calib3d opencv_imgproc
                        opencv_features2d)
  md_setup_target(microdistort_test_support)
endif()

if(BUILD_TESTING AND MD_BUILD_TESTS)
  file(GLOB_RECURSE md_test_sources CONFIGURE_DEPENDS
    "${PROJECT_SOURCE_DIR}/test/*.cpp" "${PROJECT_SOURCE_DIR}/test/*.hpp")
  list(FILTER md_test_sources EXCLUDE REGEX "/test/support/")
  # The real-image tests read JPEGs: without imgcodecs they are not built.
  if(NOT TARGET opencv_imgcodecs)
    list(FILTER md_test_sources EXCLUDE REGEX "test_real_images\\.cpp$")
    message(STATUS "microdistort: OpenCV imgcodecs not found, the real-image tests are not built")
  endif()
  add_executable(opencv_test_microdistort ${md_test_sources})
  # Tests include internal headers (../src/*.hpp), some of which expose Eigen types.
  target_link_libraries(opencv_test_microdistort PRIVATE opencv_microdistort microdistort_test_support
                        Eigen3::Eigen GTest::gtest)
  if(TARGET opencv_imgcodecs)
    target_link_libraries(opencv_test_microdistort PRIVATE opencv_imgcodecs)
  endif()
  if(MD_ENABLE_SANITIZERS)
    # The long real-image tests (a dozen multi-view fits) run in the Release tree only.
    target_compile_definitions(opencv_test_microdistort PRIVATE MD_SANITIZED_BUILD=1)
  endif()
  # The real images stay outside the repository, in the project's shared/ folder beside it.
  target_compile_definitions(opencv_test_microdistort PRIVATE MD_TEST_DATA_DIR="${md_test_data_dir}"
    MD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  md_setup_target(opencv_test_microdistort)
  # PRE_TEST: list the cases when ctest runs, so a crashing test binary cannot break the build.
  # NO_PRETTY_VALUES: CTest names are gtest's own (Suite.test/<index>), usable in --gtest_filter.
  gtest_discover_tests(opencv_test_microdistort
    DISCOVERY_MODE PRE_TEST
    NO_PRETTY_VALUES
    DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
    PROPERTIES LABELS "accuracy")
  if(MD_DISPATCH_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    # The kernel tests once more without AVX-512, so that an AVX-512 machine also runs the AVX2
    # variant (OpenCV reads OPENCV_CPU_DISABLE at start-up; elsewhere this repeats the same run).
    add_test(NAME microdistort_kernels_without_avx512
             COMMAND opencv_test_microdistort
                     "--gtest_filter=Microdistort_BatchEval.*:Microdistort_DenseProducts.*:Microdistort_ForwardPoints.*:Microdistort_InversePoints.*:Microdistort_NewtonStep.*:Microdistort_MapAccuracy.*:Microdistort_Map.*:Microdistort_GenericDistortion.points_*"
             WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
    set_tests_properties(microdistort_kernels_without_avx512 PROPERTIES
      ENVIRONMENT "OPENCV_CPU_DISABLE=AVX512-SKX" LABELS "accuracy")
  endif()
endif()

if(BUILD_TESTING AND MD_BUILD_PERF_TESTS)
  file(GLOB_RECURSE md_perf_sources CONFIGURE_DEPENDS
    "${PROJECT_SOURCE_DIR}/perf/*.cpp" "${PROJECT_SOURCE_DIR}/perf/*.hpp")
  add_executable(opencv_perf_microdistort ${md_perf_sources})
  target_link_libraries(opencv_perf_microdistort PRIVATE opencv_microdistort GTest::gtest)
  md_setup_target(opencv_perf_microdistort)
  # A smoke run of the perf cases, as OpenCV's own opencv_sanity_<module> entry; the fits of 5 000
  # and 20 000 nodes (minutes in the sanitizer build) are left to real perf runs.
  add_test(NAME opencv_sanity_microdistort
           COMMAND opencv_perf_microdistort --perf_min_samples=1 "--gtest_filter=${MD_PERF_SMOKE_FILTER}"
           WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
  set_tests_properties(opencv_sanity_microdistort PROPERTIES LABELS "perf")
endif()

# ---- samples ----
if(MD_BUILD_EXAMPLES)
  # As OpenCV's own module samples (ocv_add_samples): imgcodecs, videoio and highgui.
  if(TARGET opencv_imgcodecs AND TARGET opencv_videoio)
    file(GLOB md_sample_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/samples/*.cpp")  # not recursive, as OpenCV
    foreach(md_sample ${md_sample_sources})
      get_filename_component(md_sample_name "${md_sample}" NAME_WE)
      set(md_sample_target example_microdistort_${md_sample_name})
      add_executable(${md_sample_target} "${md_sample}")
      target_link_libraries(${md_sample_target} PRIVATE opencv_microdistort opencv_imgcodecs opencv_videoio)
      if(TARGET opencv_highgui)
        target_link_libraries(${md_sample_target} PRIVATE opencv_highgui)
      endif()
      md_setup_target(${md_sample_target})
    endforeach()
    # The apps end to end, as a user runs them (cmake/md_sample_apps_test.cmake). The real-image
    # part is left to the Release tree: its fit takes minutes under the sanitizers.
    if(BUILD_TESTING)
      set(md_shared_image "")
      if(NOT MD_ENABLE_SANITIZERS)
        set(md_shared_image "${PROJECT_SOURCE_DIR}/../shared/data/dot-grids/dot_pattern_05.jpg")
      endif()
      add_test(NAME microdistort_sample_apps
        COMMAND "${CMAKE_COMMAND}" "-DMD_BIN_DIR=${PROJECT_BINARY_DIR}/bin"
          "-DMD_WORK_DIR=${PROJECT_BINARY_DIR}/sample-apps-test" "-DMD_SHARED_IMAGE=${md_shared_image}"
          -P "${PROJECT_SOURCE_DIR}/cmake/md_sample_apps_test.cmake")
      set_tests_properties(microdistort_sample_apps PROPERTIES LABELS "samples")
    endif()
  else()
    message(STATUS "microdistort: OpenCV imgcodecs or videoio not found, samples are not built")
  endif()
endif()

# ---- accuracy benchmark (bench/accuracy, standalone only) ----
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/accuracy/CMakeLists.txt)
  add_subdirectory(bench/accuracy)
endif()

# ---- speed benchmark against calib3d (bench/perf, standalone only) ----
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/perf/CMakeLists.txt)
  add_subdirectory(bench/perf)
endif()

# ---- fuzz targets (libFuzzer, standalone only) ----
if(MD_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---- install + CMake package (find_package(microdistort) -> microdistort::microdistort) ----
include(CMakePackageConfigHelpers)
set(md_cmake_install_dir "${CMAKE_INSTALL_LIBDIR}/cmake/microdistort")
install(TARGETS opencv_microdistort EXPORT microdistortTargets
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
# Public headers only, beside OpenCV's own (<prefix>/include/opencv4/opencv2/...).
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/opencv2"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/opencv4"
  FILES_MATCHING PATTERN "*.hpp")
install(EXPORT microdistortTargets
  NAMESPACE microdistort::
  DESTINATION "${md_cmake_install_dir}")
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/microdistortConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/microdistortConfig.cmake"
  INSTALL_DESTINATION "${md_cmake_install_dir}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/microdistortConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)   # 0.x: minor versions may break the API
install(FILES "${PROJECT_BINARY_DIR}/microdistortConfig.cmake"
              "${PROJECT_BINARY_DIR}/microdistortConfigVersion.cmake"
  DESTINATION "${md_cmake_install_dir}")

# The package works from a clean prefix: install there, then configure, build and run a tiny
# downstream project (scripts/consumer) against it.
if(BUILD_TESTING)
  add_test(NAME microdistort_consumer
    COMMAND "${CMAKE_COMMAND}"
      "-DMD_BUILD_DIR=${PROJECT_BINARY_DIR}"
      "-DMD_CONSUMER_SOURCE_DIR=${PROJECT_SOURCE_DIR}/scripts/consumer"
      "-DMD_WORK_DIR=${PROJECT_BINARY_DIR}/consumer-test"
      "-DMD_CONFIG=$<CONFIG>"
      "-DMD_GENERATOR=${CMAKE_GENERATOR}"
      "-DMD_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DMD_CXX_FLAGS=$<$<BOOL:${MD_ENABLE_SANITIZERS}>:-fsanitize=address,undefined>"
      "-DMD_OPENCV_DIR=${OpenCV_DIR}"
      -P "${PROJECT_SOURCE_DIR}/cmake/md_consumer_test.cmake")
  set_tests_properties(microdistort_consumer PROPERTIES LABELS "package")
endif()
