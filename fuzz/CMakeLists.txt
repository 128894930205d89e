# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.

# libFuzzer targets (MD_BUILD_FUZZERS, Clang only; scripts/run_fuzz.sh builds and runs them).
# md_setup_target gives them the sanitizer and coverage flags of every target of the tree; only
# the executable links libFuzzer's main.
add_executable(microdistort_fuzz_read_model fuzz_read_model.cpp)
target_link_libraries(microdistort_fuzz_read_model PRIVATE opencv_microdistort)
md_setup_target(microdistort_fuzz_read_model)
target_compile_options(microdistort_fuzz_read_model PRIVATE -fsanitize=fuzzer)
target_link_options(microdistort_fuzz_read_model PRIVATE -fsanitize=fuzzer)
