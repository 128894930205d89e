# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.

# CTest driver (cmake -P) of the calibrate and undistort apps end to end, as a user runs them: the
# synthetic sample renders a chessboard image; calibrate detects it (as a board that may be larger
# than the view), fits, and writes the model, the points file and its four pictures; calibrate
# reads the points file back; undistort corrects the image; dic_virtual_strain measures the virtual
# strain of the corrections on a synthetic speckle pair, then again from the files it wrote, and
# ours at the points must leave less than OpenCV's best. With the project's shared data present
# (MD_SHARED_IMAGE), calibrate and undistort also run on a real dot-grid image.
# Inputs: MD_BIN_DIR (the samples), MD_WORK_DIR, MD_SHARED_IMAGE (may not exist).

foreach(var MD_BIN_DIR MD_WORK_DIR)
  if(NOT ${var})
    message(FATAL_ERROR "md_sample_apps_test: ${var} is not set")
  endif()
endforeach()
file(REMOVE_RECURSE "${MD_WORK_DIR}")
file(MAKE_DIRECTORY "${MD_WORK_DIR}")

function(md_app expected step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  WORKING_DIRECTORY "${MD_WORK_DIR}")
  if(NOT rc STREQUAL "${expected}")
    message(FATAL_ERROR "md_sample_apps_test: ${step} exited with ${rc}, expected ${expected}:\n${out}\n${err}")
  endif()
  message(STATUS "${step}:\n${out}")
  set(md_last_output "${out}\n${err}" PARENT_SCOPE)
endfunction()

function(md_expect_files)
  foreach(f ${ARGN})
    if(NOT EXISTS "${MD_WORK_DIR}/${f}")
      message(FATAL_ERROR "md_sample_apps_test: ${f} was not written")
    endif()
  endforeach()
endfunction()

set(bin "${MD_BIN_DIR}")
md_app(0 "synthetic render" "${bin}/example_microdistort_calibrate_synthetic" --out=render)
md_app(0 "calibrate a chessboard image" "${bin}/example_microdistort_calibrate" render/distorted.png
       --target=chessboard --board=5x4 --pitch=50 --model=board/model.yml --out=board --points=board/points.yml)
if(NOT md_last_output MATCHES "357 chessboard corners" OR NOT md_last_output MATCHES "reliable: +yes")
  message(FATAL_ERROR "md_sample_apps_test: calibrate did not find the whole board or the fit is not reliable")
endif()
md_expect_files(board/model.yml board/points.yml board/distortion_field.png board/radial_profile.png
                board/residuals.png board/uncertainty.png)
md_app(0 "calibrate from the points file" "${bin}/example_microdistort_calibrate" board/points.yml
       --model=points/model.yml --out=points)
md_app(0 "undistort" "${bin}/example_microdistort_undistort" board/model.yml render/distorted.png --out=corrected --alpha=0)
md_expect_files(corrected/distorted.png)
md_app(1 "undistort refuses an image of another size" "${bin}/example_microdistort_undistort" board/model.yml
       render/distortion_field.png --out=wrong)
md_app(1 "calibrate without an input prints its help" "${bin}/example_microdistort_calibrate")
md_app(1 "calibrate refuses an option without its value" "${bin}/example_microdistort_calibrate" board/points.yml
       -o spaced)
if(NOT md_last_output MATCHES "--out needs a value" OR EXISTS "${MD_WORK_DIR}/true")
  message(FATAL_ERROR "md_sample_apps_test: '-o spaced' was not refused with a message")
endif()

# The DIC sample prints "ours at the points / OpenCV's best: R" with R to two decimals.
function(md_expect_ours_beat_opencv step)
  string(REGEX MATCH "ours at the points / OpenCV's best: ([0-9.]+)" ratio_line "${md_last_output}")
  set(ratio "${CMAKE_MATCH_1}")
  if(NOT ratio_line OR NOT ratio MATCHES "^0\\.[0-9]+$")
    message(FATAL_ERROR "md_sample_apps_test: ${step}: ours at the points did not leave less virtual strain than "
                        "OpenCV's best ('${ratio_line}')")
  endif()
endfunction()
set(dic "${bin}/example_microdistort_dic_virtual_strain")
md_app(0 "DIC virtual strain, synthetic" "${dic}" --synthetic --width=816 --height=680 --views=2 --out=dic)
md_expect_files(dic/strain_maps.png dic/strain.csv dic/points.yml dic/reference.png dic/current.png)
md_expect_ours_beat_opencv("DIC virtual strain, synthetic")
md_app(0 "DIC virtual strain from the files" "${dic}" --points=dic/points.yml --reference=dic/reference.png
       --current=dic/current.png --out=dic_files)
md_expect_files(dic_files/strain_maps.png dic_files/strain.csv)
md_expect_ours_beat_opencv("DIC virtual strain from the files")
md_app(1 "DIC virtual strain refuses a missing --reference file" "${dic}" --points=dic/points.yml
       --reference=dic/missing.png --current=dic/current.png --out=dic_missing)
if(NOT md_last_output MATCHES "--reference: no such file" OR EXISTS "${MD_WORK_DIR}/dic_missing")
  message(FATAL_ERROR "md_sample_apps_test: the missing --reference file was not refused with a message")
endif()

if(MD_SHARED_IMAGE AND EXISTS "${MD_SHARED_IMAGE}")
  md_app(0 "calibrate a real dot grid" "${bin}/example_microdistort_calibrate" "${MD_SHARED_IMAGE}"
         --model=real/model.yml --out=real)
  md_expect_files(real/distortion_field.png real/radial_profile.png real/residuals.png real/uncertainty.png)
  md_app(0 "undistort the real dot grid" "${bin}/example_microdistort_undistort" real/model.yml "${MD_SHARED_IMAGE}"
         --out=real/corrected)
else()
  message(STATUS "md_sample_apps_test: real image not found: ${MD_SHARED_IMAGE} (the project's shared/data): "
                 "the real-image run is skipped")
endif()
