// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The standalone build's stand-in for what OpenCV's build provides a dispatched file in-tree: the
// declarations of the variants CMakeLists.txt compiles (<name>.simd_declarations.hpp there) and
// MD_DISPATCH, which calls the best one this CPU supports (CV_CPU_DISPATCH there). Included by a
// <name>.dispatch.cpp after its baseline variant, with MD_SIMD_FILE naming <name>.simd.hpp; not
// guarded, since each dispatched file includes it once.

#ifdef __OPENCV_BUILD
#  error "standalone_dispatch.hpp is for the standalone build: in-tree, include <name>.simd_declarations.hpp"
#endif

#define CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY
#undef CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN
#undef CV_CPU_OPTIMIZATION_NAMESPACE_END
#ifdef MD_DISPATCH_AVX2
#  define CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN namespace opt_AVX2 {
#  define CV_CPU_OPTIMIZATION_NAMESPACE_END }
#  include MD_SIMD_FILE
#  undef CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN
#  undef CV_CPU_OPTIMIZATION_NAMESPACE_END
#endif
#ifdef MD_DISPATCH_AVX512_SKX
#  define CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN namespace opt_AVX512_SKX {
#  define CV_CPU_OPTIMIZATION_NAMESPACE_END }
#  include MD_SIMD_FILE
#  undef CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN
#  undef CV_CPU_OPTIMIZATION_NAMESPACE_END
#endif
#undef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY
#undef MD_SIMD_FILE

#ifndef MD_DISPATCH
// The best variant compiled and supported (none but the baseline after cv::setUseOptimized(false),
// which clears checkHardwareSupport).
#  ifdef MD_DISPATCH_AVX512_SKX
#    define MD_CALL_AVX512_SKX(fn, args) \
    if (checkHardwareSupport(CV_CPU_AVX512_SKX)) \
        return opt_AVX512_SKX::fn args;
#  else
#    define MD_CALL_AVX512_SKX(fn, args)
#  endif
#  ifdef MD_DISPATCH_AVX2
#    define MD_CALL_AVX2(fn, args) \
    if (checkHardwareSupport(CV_CPU_AVX2) && checkHardwareSupport(CV_CPU_FMA3)) \
        return opt_AVX2::fn args;
#  else
#    define MD_CALL_AVX2(fn, args)
#  endif
#  define MD_DISPATCH(fn, args) \
    MD_CALL_AVX512_SKX(fn, args) \
    MD_CALL_AVX2(fn, args) \
    return cpu_baseline::fn args
#endif
