// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#ifndef OPENCV_MICRODISTORT_PRECOMP_HPP
#define OPENCV_MICRODISTORT_PRECOMP_HPP

#include "opencv2/microdistort.hpp"
#include "opencv2/core/utility.hpp"
#include "opencv2/imgproc.hpp"
#include "opencv2/calib3d.hpp"

#ifdef __OPENCV_BUILD
#  include "opencv2/core/private.hpp"
#else
#  include "opencv2/core/simd_intrinsics.hpp"   // must precede hal/intrin.hpp outside OpenCV's build
#  define CV_INSTRUMENT_REGION()
#endif
#include "opencv2/core/hal/intrin.hpp"

// Outside a dispatched variant the kernels compile into the baseline namespace (the standalone
// build has no OpenCV dispatcher; CMakeLists.txt adds the AVX2 and AVX-512 variants, see
// standalone_dispatch.hpp).
#ifndef CV_CPU_OPTIMIZATION_NAMESPACE
#  define CV_CPU_OPTIMIZATION_NAMESPACE cpu_baseline
#  define CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN namespace cpu_baseline {
#  define CV_CPU_OPTIMIZATION_NAMESPACE_END }
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#endif // OPENCV_MICRODISTORT_PRECOMP_HPP
