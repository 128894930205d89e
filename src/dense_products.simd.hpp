// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// The kernels behind dense_products.hpp, compiled once per instruction set (baseline and AVX2:
// in-tree via ocv_add_dispatched_file, standalone by CMakeLists.txt). Eigen's kernels are inline
// templates, so a variant must compile them in a namespace of its own (dense_products.avx2.cpp):
// otherwise the linker keeps one copy for all variants, possibly an AVX2 one on a CPU without it.
// The interface is therefore plain data: column-major arrays with their leading dimensions.

#include <Eigen/Core>
#include <Eigen/Cholesky>

namespace cv {
namespace microdistort {
namespace detail {

CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void gramLowerUpdateKernel(const double* A, int rows, int cols, int lda, double* C, int ldc);
void productKernel(bool transposeA, const double* A, int aRows, int aCols, int lda, const double* B, int bCols,
                   int ldb, double* C, int ldc);
bool choleskyKernel(double* M, int n, int ld);
void choleskySolveKernel(const double* L, int n, int ld, double* B, int nrhs, int ldb);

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

#endif // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END

}}} // namespace cv::microdistort::detail
