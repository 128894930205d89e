// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// DIC mode of the accuracy benchmark: the virtual strain that image correlation reports on a
// rigidly translated speckle plate seen through a distortion truth, raw, corrected by the truth
// itself, by OpenCV's single-view models and by ours from 1 to K calibration views, each
// correction applied at the points and to the images.

#ifndef OPENCV_MICRODISTORT_BENCH_DIC_STRAIN_HPP
#define OPENCV_MICRODISTORT_BENCH_DIC_STRAIN_HPP

#include "opencv2/core.hpp"
#include <string>

namespace mdbench {

struct DicStrainOptions
{
    cv::Size size;                  //!< image size, px
    double pitch = 100;             //!< calibration target pitch in the image, px
    double sigma = 0.05;            //!< node noise, px
    cv::Point2d shift = cv::Point2d(25, 15);   //!< rigid translation of the plate, px
    double noiseGrey = 0.5;         //!< image noise, grey levels (then 8-bit rounding)
    double psfSigma = 0.6;          //!< Gaussian point-spread function, px
    int step = 10;                  //!< DIC grid step, px
    int subsetRadius = 15;          //!< DIC subsets of (2r + 1)^2 px
    int strainRadius = 8;           //!< strain windows of (2m) * step px
    std::string views = "1,2,4,8,16";   //!< calibration view counts
    uint64 seed = 4;                //!< the first seed of plate, image noise and calibration views
    int seeds = 1;                  //!< seeds seed, seed + 1, ..., each a table of its own
    std::string out;                //!< output directory (CSV); empty = none
};

/** Prints, for each seed, the table (worst component's RMS strain, µε, and each component) and
    the checks: the module's resampler with the truth's own map <= 1.5 x the undistorted control;
    ours from one view <= 0.5 x OpenCV's best single-view model, each applied its best way; our
    point-level correction <= our image-level correction with cv::remap INTER_CUBIC; ours falls
    with the number of views, and from the most views is <= 2 x the truth's own correction. Then
    each check over all seeds, with the seeds where it fails and their values.
    @return the number of checks that fail on at least one seed. */
int runDicStrain(const DicStrainOptions& options);

} // namespace mdbench

#endif
