// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Side-by-side benchmark: GenericDistortion::initUndistortRectifyMap / undistortPoints /
// distortPoints against cv::initUndistortRectifyMap / cv::undistortPoints / cv::projectPoints
// (5-coefficient model) in one process, for the benchmark's own model and for the automatic fits of the
// accuracy and strongest stress truths (test/support) at each size. Each
// case alternates ours and OpenCV's calls (so that load from other processes hits both alike) and
// reports the median of the repeats and the ratio ours / OpenCV, single-threaded
// (cv::setNumThreads(1)) and with all threads; single-threaded also the ratio of the calling
// thread's CPU time, which the load of other processes on a shared machine does not inflate. Peak
// extra memory of map generation is measured by counting every operator new / delete during the
// call (the output maps are allocated beforehand;
// the library allocates its working memory with std::vector; OpenCV's own malloc-based buffers,
// if any, are not seen). Last, the time of fit() with the automatic selection for 500, 5 040 and
// 20 000 nodes, single-threaded (no OpenCV counterpart).
//
// Usage: microdistort_bench_perf [--repeats=N] [--quick]   (--quick: 2448x2048, 1e5 points, 500 nodes)
// With OPENCV_CPU_DISABLE=AVX512-SKX in the environment, both sides run without AVX-512.

#include "perf_models.hpp"
#include "support/truths.hpp"
// Internal headers (as the accuracy tests include them): the map statistics are printed and the
// looser map tolerance is timed directly.
#include "src/dense_map.hpp"
#include "src/persistence.hpp"

#include "opencv2/core/utility.hpp"

#include <atomic>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>

namespace {

std::atomic<long long> g_current(0), g_peak(0);

void* countedAlloc(std::size_t n)
{
    // A 16-byte header keeps the size and the alignment of malloc.
    void* p = std::malloc(n + 16);
    if (!p)
        throw std::bad_alloc();
    *static_cast<std::size_t*>(p) = n;
    const long long cur = g_current += (long long)n;
    long long peak = g_peak.load();
    while (cur > peak && !g_peak.compare_exchange_weak(peak, cur)) {}
    return static_cast<char*>(p) + 16;
}

void countedFree(void* p)
{
    if (!p)
        return;
    void* base = static_cast<char*>(p) - 16;
    g_current -= (long long)*static_cast<std::size_t*>(base);
    std::free(base);
}

} // namespace

void* operator new(std::size_t n) { return countedAlloc(n); }
void* operator new[](std::size_t n) { return countedAlloc(n); }
void operator delete(void* p) noexcept { countedFree(p); }
void operator delete[](void* p) noexcept { countedFree(p); }

namespace {

using namespace cv;
using namespace opencv_test::perf_models;

double nowMs()
{
    return (double)getTickCount() * 1e3 / getTickFrequency();
}

/** CPU time of the calling thread, ms: with one thread parallel_for_ runs the body inline, so this
    excludes the time the process waits for a core on a shared machine. */
double threadCpuMs()
{
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/** Medians (ms) of one side: wall clock and the calling thread's CPU time. */
struct Timing
{
    double wall = 0, cpu = 0;
};

/** Alternates a and b `repeats` times (after one warm-up call each). */
template<class A, class B>
void sideBySide(int repeats, A a, B b, Timing& ta, Timing& tb)
{
    a();
    b();
    std::vector<double> wa, wb, ca, cb;
    for (int r = 0; r < repeats; r++)
    {
        double t0 = nowMs(), c0 = threadCpuMs();
        a();
        wa.push_back(nowMs() - t0);
        ca.push_back(threadCpuMs() - c0);
        t0 = nowMs();
        c0 = threadCpuMs();
        b();
        wb.push_back(nowMs() - t0);
        cb.push_back(threadCpuMs() - c0);
    }
    ta.wall = median(wa);
    ta.cpu = median(ca);
    tb.wall = median(wb);
    tb.cpu = median(cb);
}

/** The internal model of a fitted GenericDistortion (through its persisted state). */
cv::microdistort::detail::DistortionModel internalModel(const microdistort::GenericDistortion& g)
{
    FileStorage fs("model.yml", FileStorage::WRITE | FileStorage::MEMORY);
    g.write(fs);
    const std::string text = fs.releaseAndGetString();
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    cv::microdistort::detail::ModelState s;
    cv::microdistort::detail::readState(in.root(), s);
    return s.model;
}

/** The adaptive lattice that computeUndistortMaps builds for `model` at `size` (tolerance tolPx, 0 =
    the default), as "N cells of a..b px, E exact cells, K model evaluations"; info receives all of it. */
std::string latticeSummary(const cv::microdistort::detail::DistortionModel& model, Size size, double tolPx,
                           cv::microdistort::detail::MapBuildInfo& info)
{
    Mat a, b;
    cv::microdistort::detail::computeUndistortMaps(model, size, Matx33d::eye(), CV_32FC1, a, b, &info, tolPx);
    return format("%d cells of %d..%d px, %d exact cells, %zu model evaluations", info.leaves, info.finestCell,
                  info.coarsestCell, info.exactCells, info.evaluations);
}

const char* typeName(int t)
{
    return t == CV_32FC1 ? "CV_32FC1" : t == CV_32FC2 ? "CV_32FC2" : "CV_16SC2";
}

/** The models a user's fit returns: the accuracy benchmark's truths and the strongest stress
    truths, as functions of the image size. */
std::vector<Ptr<opencv_test::DistortionTruth> > userTruths(Size size)
{
    using namespace opencv_test;
    std::vector<Ptr<DistortionTruth> > truths;
    for (TruthKind kind : allTruthKinds())
        if (kind != TRUTH_NONE)
            truths.push_back(makeTruth(kind, size));
    truths.push_back(makeStrongDivisionTruth(size));
    truths.push_back(makeWideAngleTruth(size, 100));
    truths.push_back(makeLocalBumpsTruth(size, 60 * halfDiagonal(size) / halfDiagonal(defaultTruthImageSize()), 0x10ca1));
    return truths;
}

} // namespace

/** One table row per map type and thread count: `ours(m1type, map1, map2)` against
    cv::initUndistortRectifyMap with calib3d's 5-coefficient model, side by side; with `memory`,
    also the peak extra memory of one call of ours; with `worst`, the largest single-threaded CPU
    ratio and all-thread wall ratio are accumulated into worst[0] and worst[1]. */
template<class Ours>
void mapRows(Size size, const std::vector<int>& types, int repeats, int allThreads, bool memory, Ours ours,
             double* worst = nullptr)
{
    Mat K, dist;
    opencvCamera(size, K, dist);
    for (int m1type : types)
    {
        Mat m1, m2, o1, o2;
        allocateMaps(size, m1type, m1, m2);
        allocateMaps(size, m1type, o1, o2);
        for (int threads : { 1, allThreads })
        {
            setNumThreads(threads);
            Timing tOurs, tOcv;
            sideBySide(repeats, [&] { ours(m1type, m1, m2); },
                       [&] { cv::initUndistortRectifyMap(K, dist, noArray(), K, size, m1type, o1, o2); }, tOurs, tOcv);
            std::string mem;
            if (memory)
            {
                const long long base = g_current.load();
                g_peak = base;
                ours(m1type, m1, m2);
                mem = format("%7.0f KB", (double)(g_peak.load() - base) / 1024.0);
            }
            if (worst)
                worst[threads == 1 ? 0 : 1] = std::max(worst[threads == 1 ? 0 : 1],
                                                       threads == 1 ? tOurs.cpu / tOcv.cpu : tOurs.wall / tOcv.wall);
            std::printf("%-26s %7d %9.2f %9.2f %7.3f %9s %s\n",
                        format("%dx%d %s", size.width, size.height, typeName(m1type)).c_str(), threads, tOurs.wall,
                        tOcv.wall, tOurs.wall / tOcv.wall,
                        threads == 1 ? format("%.3f", tOurs.cpu / tOcv.cpu).c_str() : "-", mem.c_str());
        }
    }
}

int main(int argc, char** argv)
{
    int repeats = 15;
    bool quick = false;
    for (int i = 1; i < argc; i++)
    {
        if (std::strncmp(argv[i], "--repeats=", 10) == 0)
            repeats = std::max(1, std::atoi(argv[i] + 10));
        else if (std::strcmp(argv[i], "--quick") == 0)
            quick = true;
    }
    const int allThreads = getNumThreads();
    std::vector<Size> sizes = { Size(640, 480), Size(1920, 1080), Size(2448, 2048), Size(4096, 3000) };
    if (quick)
        sizes = { Size(2448, 2048) };
    std::printf("microdistort side-by-side benchmark: median of %d alternating repeats, ratio = ours / OpenCV\n", repeats);
    std::printf("OpenCV %s, threads available: %d, model: 6 control radii + 6x5 thin-plate lattice (fitted)\n",
                CV_VERSION, allThreads);
    // The module's kernels and OpenCV's follow the same switch (OPENCV_CPU_DISABLE=AVX512-SKX
    // measures both without AVX-512).
    std::printf("SIMD: %s\n\n", checkHardwareSupport(CV_CPU_AVX512_SKX) ? "AVX-512 (SKX)"
                : checkHardwareSupport(CV_CPU_AVX2) ? "AVX2 (AVX-512 unavailable or disabled)" : "baseline");

    std::printf("ratio = wall-clock medians; cpu ratio (1 thread) = medians of the calling thread's CPU time\n");
    std::printf("%-26s %7s %9s %9s %7s %9s %10s\n", "initUndistortRectifyMap", "threads", "ours ms", "opencv ms",
                "ratio", "cpu ratio", "extra mem");
    for (const Size& size : sizes)
    {
        const Ptr<microdistort::GenericDistortion> model = fittedModel(size);
        const cv::microdistort::detail::DistortionModel inner = internalModel(*model);
        cv::microdistort::detail::MapBuildInfo info;
        const std::string lattice = latticeSummary(inner, size, 0, info);
        std::printf("  %dx%d lattice: %s, worst sampled error %.2e px\n", size.width, size.height, lattice.c_str(),
                    info.worstSampledError);
        mapRows(size, { CV_32FC1, CV_32FC2, CV_16SC2 }, repeats, allThreads, true,
                [&](int m1type, Mat& m1, Mat& m2) { model->initUndistortRectifyMap(size, m1type, m1, m2); });
    }

    // The fixed model above is a hard case for the lattice (a nearly interpolating thin plate, whose
    // centres need fine cells); the automatic fit of the same grid is what create() gives a user.
    std::printf("\nthe automatic fit (create() with default Params) of the same grid:\n");
    for (const Size& size : sizes)
    {
        const SyntheticGrid g = makeSyntheticGrid(size);
        const Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::create();
        model->fit(g.target, g.image, size);
        cv::microdistort::detail::MapBuildInfo info;
        const std::string lattice = latticeSummary(internalModel(*model), size, 0, info);
        std::printf("  %dx%d: %d radii, lattice %dx%d, polynomial degree %d; %s\n", size.width, size.height,
                    model->getNumControlRadii(), model->getControlLattice().width, model->getControlLattice().height,
                    model->getPolynomialDegree(), lattice.c_str());
        mapRows(size, { CV_32FC1 }, repeats, allThreads, false,
                [&](int m1type, Mat& m1, Mat& m2) { model->initUndistortRectifyMap(size, m1type, m1, m2); });
    }

    // The models the automatic fit returns for the accuracy and stress truths at each size: how fast
    // the field bends per pixel (and so the lattice) is the user's, not the benchmark's.
    std::printf("\nthe automatic fit of each accuracy truth and the strongest stress truths at each size "
                "(~500 nodes, pitch 100 px at 2448 px width, 0.05 px noise):\n");
    for (const Size& size : sizes)
    {
        double worst[2] = { 0, 0 };   // largest 1-thread CPU-time and all-thread wall ratio
        for (const Ptr<opencv_test::DistortionTruth>& truth : userTruths(size))
        {
            RNG rng(0x5eed);
            const opencv_test::SyntheticView v =
                opencv_test::makeGridView(*truth, size, 100.0 * size.width / 2448, 0.05, rng);
            const Ptr<microdistort::GenericDistortion> model = microdistort::GenericDistortion::create();
            setNumThreads(allThreads);
            model->fit(v.objectPoints, v.imagePoints, size);
            cv::microdistort::detail::MapBuildInfo info;
            const std::string lattice = latticeSummary(internalModel(*model), size, 0, info);
            std::printf("  %s at %dx%d (%zu nodes): %d radii, lattice %dx%d, polynomial degree %d; %s\n",
                        truth->name().c_str(), size.width, size.height, v.imagePoints.size(), model->getNumControlRadii(),
                        model->getControlLattice().width, model->getControlLattice().height,
                        model->getPolynomialDegree(), lattice.c_str());
            mapRows(size, { CV_32FC1, CV_16SC2 }, repeats, allThreads, false,
                    [&](int m1type, Mat& m1, Mat& m2) { model->initUndistortRectifyMap(size, m1type, m1, m2); },
                    worst);
        }
        std::printf("  %dx%d worst over these models: cpu ratio (1 thread) %.3f, ratio (%d threads) %.3f\n",
                    size.width, size.height, worst[0], allThreads, worst[1]);
    }

    // The looser tolerance the maps promise at the largest sizes (within 1e-3 px of the model).
    {
        const Size size(2448, 2048);
        const double tol = 7.5e-4;
        const cv::microdistort::detail::DistortionModel inner = internalModel(*fittedModel(size));
        cv::microdistort::detail::MapBuildInfo info;
        std::printf("\ninterpolation tolerance %g px instead of %g px (detail::computeUndistortMaps):\n", tol,
                    cv::microdistort::detail::mapTolerance(size));
        std::printf("  %dx%d lattice: %s\n", size.width, size.height, latticeSummary(inner, size, tol, info).c_str());
        mapRows(size, { CV_32FC1, CV_16SC2 }, repeats, allThreads, false, [&](int m1type, Mat& m1, Mat& m2) {
            cv::microdistort::detail::computeUndistortMaps(inner, size, Matx33d::eye(), m1type, m1, m2, nullptr, tol);
        });
    }

    std::printf("\nundistortPoints, ns per point: ours = GenericDistortion::undistortPointsWithStatus (converged to\n"
                "1e-9 px: exact evaluation or remainder bound), opencv = cv::undistortPoints (default criteria: 5 iterations)\n");
    std::printf("%-10s %7s %9s %9s %7s %9s %7s\n", "points", "threads", "ours", "opencv", "ratio", "cpu ratio", "failed");
    const Size size(2448, 2048);
    const Ptr<microdistort::GenericDistortion> model = fittedModel(size);
    Mat K, dist;
    opencvCamera(size, K, dist);
    std::vector<int> counts = { 1000, 100000, 1000000 };
    if (quick)
        counts = { 100000 };
    for (int n : counts)
    {
        const Mat pts = randomImagePoints(size, n);
        Mat ours, status, ocvOut;
        for (int threads : { 1, allThreads })
        {
            setNumThreads(threads);
            Timing tOurs, tOcv;
            const int reps = n >= 1000000 ? std::max(3, repeats / 3) : repeats;
            int failed = 0;
            sideBySide(reps, [&] { failed = model->undistortPointsWithStatus(pts, ours, status); },
                       [&] { cv::undistortPoints(pts, ocvOut, K, dist, noArray(), K); }, tOurs, tOcv);
            std::printf("%-10d %7d %9.1f %9.1f %7.2f %9s %7d\n", n, threads, tOurs.wall * 1e6 / n,
                        tOcv.wall * 1e6 / n, tOurs.wall / tOcv.wall,
                        threads == 1 ? format("%.2f", tOurs.cpu / tOcv.cpu).c_str() : "-", failed);
        }
    }

    // The forward direction: OpenCV's counterpart of distorting ideal pixels is cv::projectPoints
    // of their normalised rays (x, y, 1) with zero rotation and translation; the rays are made
    // outside the timed call, which gives OpenCV the normalisation for free.
    std::printf("\ndistortPoints, ns per point: ours = GenericDistortion::distortPoints, opencv = cv::projectPoints of\n"
                "the rays K^-1 (u, 1) (made beforehand), zero rvec and tvec\n");
    std::printf("%-10s %7s %9s %9s %7s %9s\n", "points", "threads", "ours", "opencv", "ratio", "cpu ratio");
    for (int n : counts)
    {
        const Mat pts = randomImagePoints(size, n);
        const Mat rays = normalisedRays(pts, K), zero = Mat::zeros(3, 1, CV_64F);
        Mat ours, ocvOut;
        for (int threads : { 1, allThreads })
        {
            setNumThreads(threads);
            Timing tOurs, tOcv;
            const int reps = n >= 1000000 ? std::max(3, repeats / 3) : repeats;
            sideBySide(reps, [&] { model->distortPoints(pts, ours); },
                       [&] { cv::projectPoints(rays, zero, zero, K, dist, ocvOut); }, tOurs, tOcv);
            std::printf("%-10d %7d %9.1f %9.1f %7.2f %9s\n", n, threads, tOurs.wall * 1e6 / n, tOcv.wall * 1e6 / n,
                        tOurs.wall / tOcv.wall, threads == 1 ? format("%.2f", tOurs.cpu / tOcv.cpu).c_str() : "-");
        }
    }

    // Fits with the automatic selection (no OpenCV counterpart: absolute times, one thread).
    std::printf("\nfit, automatic selection, one thread (grid of radial + tangential + two 0.4-0.6 px bumps, "
                "0.05 px noise)\n%-10s %9s %9s  %s\n", "nodes", "wall s", "cpu s", "chosen");
    setNumThreads(1);
    std::vector<Size> grids = { Size(25, 20), Size(80, 63), Size(160, 125) };
    if (quick)
        grids = { Size(25, 20) };
    for (const Size& grid : grids)
    {
        const SyntheticGrid g = makeSyntheticGrid(size, grid.width, grid.height, true);
        Ptr<microdistort::GenericDistortion> fitted = microdistort::GenericDistortion::create();
        const double t0 = nowMs(), c0 = threadCpuMs();
        fitted->fit(g.target, g.image, size);
        const double wall = (nowMs() - t0) * 1e-3, cpu = (threadCpuMs() - c0) * 1e-3;
        std::printf("%-10d %9.2f %9.2f  radii %d, lattice %dx%d\n", grid.area(), wall, cpu,
                    fitted->getNumControlRadii(), fitted->getControlLattice().width, fitted->getControlLattice().height);
    }
    setNumThreads(allThreads);
    return 0;
}
