# Accuracy benchmark against OpenCV's models, polynomial warps and TPS; standalone build only.
# The truths, the renderer, the anchors and the frame-free error come from the test support
# library (test/support).
if(NOT TARGET opencv_imgcodecs)
  message(STATUS "microdistort: OpenCV imgcodecs not found, the accuracy benchmark is not built")
  return()
endif()

add_executable(microdistort_bench_accuracy
  accuracy_benchmark.cpp dic_strain.cpp dic_strain.hpp plot.cpp plot.hpp real_data.cpp real_data.hpp
  stress.cpp stress.hpp)
# The DIC mode measures with the samples' speckle plate and subset correlation (samples/*.hpp).
target_include_directories(microdistort_bench_accuracy PRIVATE "${PROJECT_SOURCE_DIR}/samples")
target_link_libraries(microdistort_bench_accuracy PRIVATE opencv_microdistort microdistort_test_support
                      opencv_imgcodecs opencv_features2d)
md_setup_target(microdistort_bench_accuracy)
