// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Real-data mode of the accuracy benchmark: cross-validation on real images, ours against the
// anchors fitted on the same detected nodes in the same run.

#ifndef OPENCV_MICRODISTORT_BENCH_REAL_DATA_HPP
#define OPENCV_MICRODISTORT_BENCH_REAL_DATA_HPP

#include <string>

namespace mdbench {

struct RealDataOptions
{
    std::string dataDir;   //!< the shared data folder: dot-grids/*.jpg, opencv-chessboard/left*.jpg
    std::string images;    //!< "all" or comma-separated dot-grid file names (without the folder)
    std::string out;       //!< output directory (CSV)
};

/** For every dot-grid image: the module's detection, then 5-fold cross-validation over the nodes
    (the same folds for every model): each model is fitted on four folds and corrects the fifth,
    whose residual after the best homography from the target is pooled over the folds. Ours
    (default parameters; a held-out node's target point as correctTargetPoints() moves it, and in
    the column "nominal" as the target lists it) against every anchor (OpenCV 5/8/12/14 coefficients, polynomial warps of
    order 3/5/7, thin-plate splines). Prints one row per image with the fit times; skips, saying
    so, when the folder is absent.
    @return the number of images where ours is above the best anchor. */
int runRealData(const RealDataOptions& options);

} // namespace mdbench

#endif
