// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The AVX-512 (SKX) variant of dense_products.simd.hpp (it replaces the one ocv_add_dispatched_file
// would generate). Eigen is renamed before anything includes it, so that the AVX-512 copies of its
// inline templates are symbols of their own and never stand in for the baseline's.
#define Eigen microdistort_eigen_avx512_skx
#include "precomp.hpp"
#include "dense_products.simd.hpp"
