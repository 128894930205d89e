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

/** forward(u) = u + sum_j basis_j(u) p_j at 50 random pixels of the 800 x 600 image. */
void expectLinearInBasis(RNG& rng, const DistortionModel& m)
{
    std::vector<double> p(m.numLinear()), bx(m.numLinear()), by(m.numLinear());
    m.getLinear(p.data());
    for (int i = 0; i < 50; i++)
    {
        const Point2d u(rng.uniform(0., 799.), rng.uniform(0., 599.));
        m.basis(u, bx.data(), by.data());
        Point2d d = u;
        for (int j = 0; j < m.numLinear(); j++)
            d += Point2d(bx[j], by[j]) * p[j];
        EXPECT_LE(cv::norm(m.forward(u) - d), 1e-9) << u;   // px
    }
}

/** The analytic Jacobian against central differences, and the Newton inverse, at 50 random pixels. */
void expectJacobianAndInverse(RNG& rng, const DistortionModel& m)
{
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

TEST(Microdistort_DistortionModel, quartic_tail_is_linear_in_its_basis)
{
    RNG rng(0x9a47);
    const DistortionModel m = makeQuarticModel(rng);
    ASSERT_EQ(3 + 2 + 2, m.numLinear());
    ASSERT_EQ(4, m.numTail());
    std::vector<double> p(m.numLinear());
    m.getLinear(p.data());
    EXPECT_EQ(m.quartic[0], p[5]);   // the quartic pair is last
    EXPECT_EQ(m.quartic[1], p[6]);
    expectLinearInBasis(rng, m);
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

// The fit builds the lattice's columns for many nodes at once (the thin plate through one
// vectorised logarithm): they must be the per-point basis' lattice entries, a node on a control
// point included.
TEST(Microdistort_DistortionModel, lattice_kernel_matches_the_basis)
{
    RNG rng(0x1a77);
    for (int kernel : { cv::microdistort::RBF_THIN_PLATE, cv::microdistort::RBF_QUINTIC })
    {
        SCOPED_TRACE(cv::format("kernel %d", kernel));
        DistortionModel m = makeQuarticModel(rng);
        m.setLattice(Size(6, 5), kernel);
        const int K = m.numControl(), M = m.numRadial();
        ASSERT_EQ(30, K);
        std::vector<Point2d> u(40);
        for (Point2d& p : u)
            p = Point2d(rng.uniform(-50., 850.), rng.uniform(-50., 650.));
        u[7] = m.origin + m.controlPoints[11] * m.scale;
        std::vector<double> phi(u.size() * K), bx(m.numLinear()), by(m.numLinear());
        m.latticeKernel(u.data(), (int)u.size(), phi.data());
        for (size_t i = 0; i < u.size(); i++)
        {
            m.basis(u[i], bx.data(), by.data());
            for (int k = 0; k < K; k++)
            {
                const double ref = bx[M + k];
                ASSERT_EQ(ref, by[M + K + k]);
                EXPECT_NEAR(ref, phi[(size_t)k * u.size() + i], 1e-13 * std::max(1.0, std::abs(ref)))
                    << "node " << i << ", control point " << k;
            }
        }
        EXPECT_NEAR(0.0, phi[(size_t)11 * u.size() + 7], 1e-12);
    }
}

TEST(Microdistort_DistortionModel, min_jacobian_determinant_over_the_image)
{
    // The thin-prism pair alone: with P1 of weight a, det dD/du = 1 + 2 a x (x normalised about the
    // COD), smallest at the leftmost undistorted position of the image, a corner's (for P2, 1 + 2 a y
    // at the topmost).
    DistortionModel m;
    m.setImageSize(Size(800, 600));
    m.center = Point2d(371.5, 322.25);
    m.useQuadratic = true;
    for (int axis = 0; axis < 2; axis++)
    {
        const double a = 0.05;
        m.quadratic = axis == 0 ? Vec2d(a, 0) : Vec2d(0, a);
        double lowest = std::numeric_limits<double>::infinity();
        for (const Point2d& corner : { Point2d(0, 0), Point2d(799, 0), Point2d(0, 599), Point2d(799, 599) })
        {
            Point2d u;
            ASSERT_TRUE(m.inverse(corner, u, 20, 1e-12));
            const Point2d v = (u - m.center) * (1.0 / m.scale);
            lowest = std::min(lowest, axis == 0 ? v.x : v.y);
        }
        EXPECT_NEAR(1 + 2 * a * lowest, m.minJacobianDeterminant(), 1e-12) << "axis " << axis;
        // At a = 0.8 the field folds the left (top) part of the image.
        m.quadratic *= 0.8 / a;
        EXPECT_LT(m.minJacobianDeterminant(), 0) << "axis " << axis;
    }
}

TEST(Microdistort_DistortionModel, quartic_tail_jacobian_and_inverse)
{
    RNG rng(0x9a48);
    expectJacobianAndInverse(rng, makeQuarticModel(rng));
}

/** The polynomial field (degree 6, 1 px or so) on the radial part of makeQuarticModel, without
    the thin-prism tail it contains; `radii` = false drops the radial part. */
DistortionModel makePolynomialModel(RNG& rng, bool radii)
{
    DistortionModel m = makeQuarticModel(rng);
    m.useQuadratic = m.useQuartic = false;
    if (!radii)
        m.setRadii(0, cv::microdistort::RBF_CUBIC);
    m.setPolynomial(6);
    for (double& c : m.polyCoeffs)
        c = rng.uniform(-2e-3, 2e-3);
    return m;
}

TEST(Microdistort_PolynomialField, terms_leave_out_what_other_parts_own)
{
    using cv::microdistort::detail::polynomialTerms;
    using cv::microdistort::detail::PolyTerm;
    for (int degree : { 2, 3, 6, 10 })
        for (bool radial : { false, true })
        {
            const std::vector<PolyTerm> terms = polynomialTerms(degree, radial);
            // Both coordinates of every product of total degree 2..d but three (two) directions.
            const int all = (degree + 1) * (degree + 2) - 6;
            EXPECT_EQ(all - 2 - (radial && degree >= 3 ? 1 : 0), (int)terms.size()) << degree;
            int cubicY = 0;
            for (const PolyTerm& t : terms)
            {
                EXPECT_GE(t.a + t.b, 2);
                EXPECT_LE(t.a + t.b, degree);
                EXPECT_FALSE(t.comp == 1 && t.a == 1 && t.b == 1);   // (xy, y^2) ~ homography
                EXPECT_FALSE(t.comp == 1 && t.a == 0 && t.b == 2);   // (x^2, xy) ~ homography
                cubicY += t.comp == 1 && t.a == 0 && t.b == 3;
            }
            EXPECT_EQ(radial || degree < 3 ? 0 : 1, cubicY);
        }
    EXPECT_TRUE(polynomialTerms(1, true).empty());
}

TEST(Microdistort_PolynomialField, legendre_series)
{
    double P[11], dP[11], d2P[11];
    for (double x : { -1.0, -0.37, 0.0, 0.81, 1.0, 1.6 })
    {
        cv::microdistort::detail::legendreSeries(x, 10, P, dP, d2P);
        EXPECT_NEAR(0.5 * (3 * x * x - 1), P[2], 1e-15);
        EXPECT_NEAR(0.5 * (5 * x * x * x - 3 * x), P[3], 1e-15);
        EXPECT_NEAR(0.125 * (35 * std::pow(x, 4) - 30 * x * x + 3), P[4], 1e-14);
        EXPECT_NEAR(1.0, std::abs(x) == 1 ? std::abs(P[10]) : 1.0, 1e-14);   // |P_k(+-1)| = 1
        const double h = 1e-5;
        double Pp[11], Pm[11], dPp[11], dPm[11];
        cv::microdistort::detail::legendreSeries(x + h, 10, Pp, dPp, nullptr);
        cv::microdistort::detail::legendreSeries(x - h, 10, Pm, dPm, nullptr);
        for (int k = 0; k <= 10; k++)
        {
            EXPECT_NEAR((Pp[k] - Pm[k]) / (2 * h), dP[k], 1e-6 * (1 + std::abs(dP[k]))) << k << " at " << x;
            EXPECT_NEAR((dPp[k] - dPm[k]) / (2 * h), d2P[k], 1e-6 * (1 + std::abs(d2P[k]))) << k << " at " << x;
        }
    }
}

TEST(Microdistort_PolynomialField, linear_in_its_basis_with_its_jacobian_and_inverse)
{
    RNG rng(0x9a49);
    for (bool radii : { true, false })
    {
        SCOPED_TRACE(radii ? "with radii" : "without radii");
        const DistortionModel m = makePolynomialModel(rng, radii);
        ASSERT_EQ((radii ? 3 : 0) + m.numPolynomial(), m.numLinear());
        ASSERT_EQ(m.numPolynomial(), m.numTail());
        ASSERT_EQ(radii ? 47 : 48, m.numPolynomial());
        std::vector<double> p(m.numLinear());
        m.getLinear(p.data());
        EXPECT_EQ(m.polyCoeffs.back(), p.back());   // the field is last
        expectLinearInBasis(rng, m);
        expectJacobianAndInverse(rng, m);
        DistortionModel field = m;   // the field alone is not negligible
        std::fill(field.radialWeights.begin(), field.radialWeights.end(), 0.0);
        EXPECT_GT(cv::norm(field.forward(Point2d(790, 590)) - Point2d(790, 590)), 0.1);   // px
    }
}

}} // namespace
