# Side-by-side speed benchmark of map generation and point correction against calib3d;
# standalone build only. The truths of the accuracy benchmark come from the test support library.
add_executable(microdistort_bench_perf perf_benchmark.cpp "${CMAKE_CURRENT_LIST_DIR}/../../perf/perf_models.hpp")
target_include_directories(microdistort_bench_perf PRIVATE "${CMAKE_CURRENT_LIST_DIR}/../../perf" "${CMAKE_CURRENT_LIST_DIR}/../..")
target_link_libraries(microdistort_bench_perf PRIVATE opencv_microdistort microdistort_test_support opencv_calib3d)
md_setup_target(microdistort_bench_perf)
