# Accuracy benchmark against OpenCV's models, polynomial warps and TPS; standalone build only.
# The truths, the renderer, the anchors and the frame-free error come from the test support
# library (test/support).
if(NOT TARGET opencv_imgcodecs)
  message(STATUS "microdistort: OpenCV imgcodecs not found, the accuracy benchmark is not built")
  return()
endif()

add_executable(microdistort_bench_accuracy
  accuracy_benchmark.cpp plot.cpp plot.hpp real_data.cpp real_data.hpp stress.cpp stress.hpp)
target_link_libraries(microdistort_bench_accuracy PRIVATE opencv_microdistort microdistort_test_support
                      opencv_imgcodecs opencv_features2d)
md_setup_target(microdistort_bench_accuracy)
