# Accuracy benchmark against OpenCV's models, polynomial warps and TPS; standalone build only.
# It compiles the gtest-free test helpers itself. test_truths.cpp and test_frame_free_error.cpp
# include test_precomp.hpp, which includes <gtest/gtest.h> standalone: hence GTest (headers only;
# no gtest symbol is used).
if(NOT TARGET opencv_imgcodecs)
  message(STATUS "microdistort: OpenCV imgcodecs not found, the accuracy benchmark is not built")
  return()
endif()
if(NOT TARGET GTest::gtest)
  find_package(GTest QUIET)
endif()
if(NOT TARGET GTest::gtest)
  message(STATUS "microdistort: GoogleTest not found, the accuracy benchmark is not built")
  return()
endif()

set(md_bench_test_dir "${CMAKE_CURRENT_LIST_DIR}/../../test")
add_executable(microdistort_bench_accuracy
  accuracy_benchmark.cpp plot.cpp plot.hpp real_data.cpp real_data.hpp stress.cpp stress.hpp
  "${md_bench_test_dir}/anchors.cpp" "${md_bench_test_dir}/anchors.hpp"
  "${md_bench_test_dir}/test_truths.cpp" "${md_bench_test_dir}/test_truths.hpp"
  "${md_bench_test_dir}/test_frame_free_error.cpp" "${md_bench_test_dir}/test_frame_free_error.hpp"
  "${md_bench_test_dir}/test_renderer.cpp" "${md_bench_test_dir}/test_renderer.hpp")
target_include_directories(microdistort_bench_accuracy PRIVATE
  "${md_bench_test_dir}" $<TARGET_PROPERTY:GTest::gtest,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(microdistort_bench_accuracy PRIVATE opencv_microdistort opencv_imgcodecs opencv_features2d)
md_setup_target(microdistort_bench_accuracy)
