// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "test_precomp.hpp"
#include "../src/distortion_model.hpp"

namespace opencv_test { namespace {

using cv::microdistort::detail::DistortionModel;

/** Radial + quadratic + quartic tails about an off-centre COD; the quartic pair of about 0.3 px at
    the corners (OpenCV's s2, s4 scale), the rest random of a few px. */
DistortionModel makeQuarticModel(RNG& rng)
{
    DistortionModel m;
    m.setImageSize(Size(800, 600));
    m.center = Point2d(371.5, 322.25);
    m.setRadii(3, cv::microdistort::RBF_CUBIC);
    m.useQuadratic = true;
    m.useQuartic = true;
    std::vector<double> p(m.numLinear());
    for (double& v : p)
        v = rng.uniform(-2e-3, 2e-3);
    m.setLinear(p.data());
    m.quartic = Vec2d(rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3));
    return m;
}

TEST(Microdistort_DistortionModel, quartic_tail_is_linear_in_its_basis)
{
    RNG rng(0x9a47);
    const DistortionModel m = makeQuarticModel(rng);
    ASSERT_EQ(3 + 2 + 2, m.numLinear());
    ASSERT_EQ(4, m.numTail());
    std::vector<double> p(m.numLinear()), bx(m.numLinear()), by(m.numLinear());
    m.getLinear(p.data());
    EXPECT_EQ(m.quartic[0], p[5]);   // the quartic pair is last
    EXPECT_EQ(m.quartic[1], p[6]);
    for (int i = 0; i < 50; i++)
    {
        const Point2d u(rng.uniform(0., 799.), rng.uniform(0., 599.));
        m.basis(u, bx.data(), by.data());
        Point2d d = u;
        for (int j = 0; j < m.numLinear(); j++)
            d += Point2d(bx[j], by[j]) * p[j];
        EXPECT_LE(cv::norm(m.forward(u) - d), 1e-9) << u;   // px
    }
    // The quartic pair alone: (x^2 + y^2)^2 about the COD, normalised units, times the scale.
    DistortionModel q = m;
    std::vector<double> only(m.numLinear(), 0.0);
    only[5] = 1e-3;
    q.setLinear(only.data());
    const Point2d u(790, 10);
    const double r2 = ((u - q.center) * (1.0 / q.scale)).dot((u - q.center) * (1.0 / q.scale));
    EXPECT_NEAR(1e-3 * r2 * r2 * q.scale, (q.forward(u) - u).x, 1e-12);
    EXPECT_EQ(0.0, (q.forward(u) - u).y);
}

TEST(Microdistort_DistortionModel, quartic_tail_jacobian_and_inverse)
{
    RNG rng(0x9a48);
    const DistortionModel m = makeQuarticModel(rng);
    const double h = 1e-4;   // px
    for (int i = 0; i < 50; i++)
    {
        const Point2d u(rng.uniform(0., 799.), rng.uniform(0., 599.));
        Matx22d J;
        m.forward(u, J);
        const Point2d jx = (m.forward(u + Point2d(h, 0)) - m.forward(u - Point2d(h, 0))) * (0.5 / h);
        const Point2d jy = (m.forward(u + Point2d(0, h)) - m.forward(u - Point2d(0, h))) * (0.5 / h);
        EXPECT_LE(cvtest::norm(J, Matx22d(jx.x, jy.x, jx.y, jy.y), NORM_INF), 1e-7) << u;
        Point2d back;
        ASSERT_TRUE(m.inverse(m.forward(u), back, 20, 1e-9)) << u;
        EXPECT_LE(cv::norm(back - u), 1e-6) << u;   // px
    }
}

}} // namespace
