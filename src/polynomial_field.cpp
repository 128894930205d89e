// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "polynomial_field.hpp"

namespace cv {
namespace microdistort {
namespace detail {

std::vector<PolyTerm> polynomialTerms(int degree, bool withRadial)
{
    CV_CheckLE(degree, kMaxPolynomialDegree, "polynomial field degree too high");
    std::vector<PolyTerm> terms;
    for (int n = 2; n <= degree; n++)
        for (int a = n; a >= 0; a--)
            for (int comp = 0; comp < 2; comp++)
            {
                const int b = n - a;
                const bool gauge = comp == 1 && ((a == 1 && b == 1) || (a == 0 && b == 2));
                const bool radial = withRadial && comp == 1 && a == 0 && b == 3;
                if (!gauge && !radial)
                    terms.push_back(PolyTerm{ comp, a, b });
            }
    return terms;
}

int numPolynomialTerms(int degree, bool withRadial)
{
    return (int)polynomialTerms(degree, withRadial).size();
}

void legendreSeries(double x, int d, double* P, double* dP, double* d2P)
{
    P[0] = 1;
    if (dP)
        dP[0] = 0;
    if (d2P)
        d2P[0] = 0;
    if (d < 1)
        return;
    P[1] = x;
    if (dP)
        dP[1] = 1;
    if (d2P)
        d2P[1] = 0;
    // (k + 1) P_{k+1} = (2k + 1) x P_k - k P_{k-1};  P'_{k+1} = P'_{k-1} + (2k + 1) P_k (and so for P'').
    for (int k = 1; k < d; k++)
    {
        P[k + 1] = ((2 * k + 1) * x * P[k] - k * P[k - 1]) / (k + 1);
        if (dP)
            dP[k + 1] = dP[k - 1] + (2 * k + 1) * P[k];
        if (d2P)
            d2P[k + 1] = d2P[k - 1] + (2 * k + 1) * dP[k];
    }
}

std::vector<double> polynomialThirdDerivativeBound(int degree, const std::vector<PolyTerm>& terms,
                                                   const std::vector<double>& coeffs)
{
    CV_CheckEQ((int)coeffs.size(), (int)terms.size(), "one coefficient per polynomial term");
    // Monomial coefficients of P_k (row k), by the same recurrence, and of its derivatives.
    const int D = std::max(degree, 0);
    std::vector<std::vector<double>> mono(D + 1, std::vector<double>(D + 1, 0.0));
    mono[0][0] = 1;
    if (D >= 1)
        mono[1][1] = 1;
    for (int k = 1; k < D; k++)
        for (int m = 0; m <= k + 1; m++)
            mono[k + 1][m] = ((m > 0 ? (2 * k + 1) * mono[k][m - 1] : 0.0) - k * mono[k - 1][m]) / (k + 1);
    // A[k][j] = sum over m of |coefficient of x^(m - j) in P_k^(j)|.
    std::vector<std::vector<double>> A(D + 1, std::vector<double>(4, 0.0));
    for (int k = 0; k <= D; k++)
        for (int j = 0; j < 4; j++)
            for (int m = j; m <= k; m++)
            {
                double falling = 1;
                for (int i = 0; i < j; i++)
                    falling *= m - i;
                A[k][j] += std::abs(mono[k][m]) * falling;
            }
    std::vector<double> K(D + 1, 0.0);
    const double binom[4] = { 1, 3, 3, 1 };
    for (size_t t = 0; t < terms.size(); t++)
    {
        const PolyTerm& p = terms[t];
        CV_CheckLE(p.a + p.b, degree, "polynomial term beyond the degree");
        double s = 0;
        for (int i = 0; i < 4; i++)
            s += binom[i] * A[p.a][i] * A[p.b][3 - i];
        K[p.a + p.b] += std::abs(coeffs[t]) * s;
    }
    return K;
}

}}} // namespace cv::microdistort::detail
