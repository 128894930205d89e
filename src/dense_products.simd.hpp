// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The kernels behind dense_products.hpp, compiled once per instruction set (baseline, AVX2 and
// AVX-512: in-tree via ocv_add_dispatched_file, standalone by CMakeLists.txt). Eigen's kernels are inline
// templates, so a variant must compile them in a namespace of its own (dense_products.avx2.cpp):
// otherwise the linker keeps one copy for all variants, possibly an AVX2 one on a CPU without it.
// The interface is therefore plain data: column-major arrays with their leading dimensions.

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace cv {
namespace microdistort {
namespace detail {

CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void gramLowerUpdateKernel(const double* A, int rows, int cols, int lda, double* C, int ldc);
void productKernel(bool transposeA, const double* A, int aRows, int aCols, int lda, const double* B, int bCols,
                   int ldb, double* C, int ldc);
bool choleskyKernel(double* M, int n, int ld);
void choleskySolveKernel(const double* L, int n, int ld, double* B, int nrhs, int ldb);
bool ldltKernel(double* M, int n, int ld, int* transpositions);
void ldltSolveKernel(const double* LD, int n, int ld, const int* transpositions, double* B, int nrhs, int ldb);
int minimumNormSolveKernel(const double* A, int rows, int cols, int lda, double threshold, const double* B, int nrhs,
                           int ldb, double* X, int ldx);

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

namespace {
typedef Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<> > ConstView;
typedef Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<> > View;
}

void gramLowerUpdateKernel(const double* A, int rows, int cols, int lda, double* C, int ldc)
{
    View c(C, cols, cols, Eigen::OuterStride<>(ldc));
    c.selfadjointView<Eigen::Lower>().rankUpdate(ConstView(A, rows, cols, Eigen::OuterStride<>(lda)).transpose());
}

void productKernel(bool transposeA, const double* A, int aRows, int aCols, int lda, const double* B, int bCols,
                   int ldb, double* C, int ldc)
{
    const ConstView a(A, aRows, aCols, Eigen::OuterStride<>(lda));
    const int inner = transposeA ? aRows : aCols;
    const ConstView b(B, inner, bCols, Eigen::OuterStride<>(ldb));
    View c(C, transposeA ? aCols : aRows, bCols, Eigen::OuterStride<>(ldc));
    if (transposeA)
        c.noalias() = a.transpose() * b;
    else
        c.noalias() = a * b;
}

bool choleskyKernel(double* M, int n, int ld)
{
    View m(M, n, n, Eigen::OuterStride<>(ld));
    const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<> > > llt(m);
    return llt.info() == Eigen::Success;
}

void choleskySolveKernel(const double* L, int n, int ld, double* B, int nrhs, int ldb)
{
    const ConstView l(L, n, n, Eigen::OuterStride<>(ld));
    View b(B, n, nrhs, Eigen::OuterStride<>(ldb));
    l.triangularView<Eigen::Lower>().solveInPlace(b);
    l.transpose().triangularView<Eigen::Upper>().solveInPlace(b);
}

bool ldltKernel(double* M, int n, int ld, int* transpositions)
{
    View m(M, n, n, Eigen::OuterStride<>(ld));
    const Eigen::LDLT<Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<> > > ldlt(m);
    for (int i = 0; i < n; i++)
        transpositions[i] = (int)ldlt.transpositionsP().coeff(i);
    return ldlt.info() == Eigen::Success;
}

// What Eigen's LDLT::solve does, from the factor and transpositions ldltKernel() left.
void ldltSolveKernel(const double* LD, int n, int ld, const int* transpositions, double* B, int nrhs, int ldb)
{
    const ConstView l(LD, n, n, Eigen::OuterStride<>(ld));
    View b(B, n, nrhs, Eigen::OuterStride<>(ldb));
    for (int i = 0; i < n; i++)
        b.row(i).swap(b.row(transpositions[i]));
    l.triangularView<Eigen::UnitLower>().solveInPlace(b);
    for (int i = 0; i < n; i++)   // D's pseudo-inverse, as Eigen's
    {
        if (std::abs(l(i, i)) > (std::numeric_limits<double>::min)())
            b.row(i) /= l(i, i);
        else
            b.row(i).setZero();
    }
    l.transpose().triangularView<Eigen::UnitUpper>().solveInPlace(b);
    for (int i = n - 1; i >= 0; i--)
        b.row(i).swap(b.row(transpositions[i]));
}

int minimumNormSolveKernel(const double* A, int rows, int cols, int lda, double threshold, const double* B, int nrhs,
                           int ldb, double* X, int ldx)
{
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(rows, cols);
    cod.setThreshold(threshold);   // before compute(): the rank decides the factorization
    cod.compute(ConstView(A, rows, cols, Eigen::OuterStride<>(lda)));
    View(X, cols, nrhs, Eigen::OuterStride<>(ldx)) = cod.solve(ConstView(B, rows, nrhs, Eigen::OuterStride<>(ldb)));
    return (int)cod.rank();
}

#endif // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END

}}} // namespace cv::microdistort::detail
