# microdistort: one CMakeLists.txt for both build modes.
#   in-tree   : OpenCV's own build (OPENCV_EXTRA_MODULES_PATH) defines ocv_define_module.
#   standalone: plain CMake against an installed OpenCV (Debian's libopencv-dev), cmake/standalone.cmake.

# ---- in-tree ----
if(COMMAND ocv_define_module)
  set(the_description "Generic lens distortion models for metrology under optical microscopes")
  if(NOT HAVE_EIGEN)
    ocv_module_disable(microdistort)   # returns
  endif()
  # Dispatched kernels (<name>.<isa>.cpp generated from src/<name>.simd.hpp, or taken from src/
  # where it exists there); must precede ocv_define_module.
  ocv_add_dispatched_file(batch_eval SSE2 AVX2 AVX512_SKX)
  ocv_add_dispatched_file(map_compute SSE2 AVX2 AVX512_SKX)
  ocv_add_dispatched_file(dense_products AVX2 AVX512_SKX)
  # Eigen needs no extra line: OpenCV links Eigen3::Eigen (OPENCV_LINKER_LIBS) into every module,
  # test and perf target, so src/ and the tests' "../src/*.hpp" includes see <Eigen/Core>.
  ocv_define_module(microdistort opencv_core opencv_imgproc opencv_calib3d WRAP python)
  # Second pass only from here on (the first pass returns inside ocv_define_module): targets exist.
  if(CV_GCC AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12's avx512fintrin.h warns on its own _mm512_undefined_* idiom (GCC bug 105593, as in
    # the standalone branch below): hundreds of warnings that are not about our code.
    set_source_files_properties("${CMAKE_CURRENT_BINARY_DIR}/batch_eval.avx512_skx.cpp"
                                "${CMAKE_CURRENT_BINARY_DIR}/map_compute.avx512_skx.cpp"
                                "${CMAKE_CURRENT_LIST_DIR}/src/dense_products.avx512_skx.cpp"
                                PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-Wno-uninitialized")
  endif()
  if(TARGET opencv_test_microdistort)
    target_compile_definitions(opencv_test_microdistort PRIVATE
      MD_TEST_DATA_DIR="${CMAKE_CURRENT_LIST_DIR}/test/data"
      MD_SHARED_DATA_DIR="${CMAKE_CURRENT_LIST_DIR}/../shared/data")
  endif()
  return()                             # never fall through into the standalone branch
endif()
# ---- end in-tree ----

# ---- standalone: against an installed OpenCV (cmake/standalone.cmake) ----
cmake_minimum_required(VERSION 3.16)
project(microdistort VERSION 0.1.0 LANGUAGES CXX)
include("${CMAKE_CURRENT_LIST_DIR}/cmake/standalone.cmake")
