// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "test_models.hpp"

namespace opencv_test {

cv::microdistort::detail::DistortionModel makeRandomModel(cv::RNG& rng, cv::Size imageSize, cv::Point2d center,
                                                          int radii, int radialKernel, cv::Size lattice,
                                                          int asymKernel, double weightRange)
{
    cv::microdistort::detail::DistortionModel m;
    m.setImageSize(imageSize);
    m.center = center;
    m.setRadii(radii, radialKernel);
    m.setLattice(lattice, asymKernel);
    m.useQuadratic = true;
    std::vector<double> p(m.numLinear(), 0.0);
    if (weightRange > 0)
        for (double& v : p)
            v = rng.uniform(-weightRange, weightRange);
    m.setLinear(p.data());
    return m;
}

} // namespace opencv_test
