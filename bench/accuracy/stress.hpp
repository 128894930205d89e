// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Stress mode of the accuracy benchmark: families of optics and node sets beyond the benchmark's
// own truths, each cell over several noise seeds, scored against the anchors fitted on the same
// nodes of the same seed.

#ifndef OPENCV_MICRODISTORT_BENCH_STRESS_HPP
#define OPENCV_MICRODISTORT_BENCH_STRESS_HPP

#include "opencv2/core.hpp"
#include <string>

namespace mdbench {

struct StressOptions
{
    cv::Size size;            //!< image size, px
    int seeds = 8;            //!< noise realisations per cell
    uint64 seed = 4;          //!< base seed
    std::string families;     //!< "all" or comma-separated: radial, centre, decentring, outliers, density, coverage, local
    std::string out;          //!< output directory (CSV)
};

/** Runs the cells of the chosen families and prints, per cell, ours and the best anchor (mean over
    the seeds), the ratio of the means, the worst seed's ratio ours / best anchor of that seed, and
    how many fits said they were not reliable; for the outlier cells also ours against the same fit
    on clean nodes and the moved nodes left in. Checks: worst seed <= 1.25 x, mean <= 1 x (and for
    outliers <= 1.25 x the clean fit with every node moved by more than 1 px rejected).
    @return the number of failed checks. */
int runStress(const StressOptions& options);

} // namespace mdbench

#endif
