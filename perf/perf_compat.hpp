// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

// Standalone stand-in for the subset of OpenCV's perf framework (opencv2/ts/ts_perf.hpp) that our
// perf tests use, over plain GoogleTest, so that the same perf/*.cpp build in both modes.
//
// Sampling: each test takes min(--perf_min_samples (default 10), declare.iterations()) samples,
// fewer when --perf_time_limit / declare.time() (default 3 s) is spent, but always at least one.
// Each sample is timed with cv::getTickCount (wall clock); TEST_CYCLE_MULTIRUN(r) divides by r.
// The sample count and the median are printed and recorded as test properties. No outlier
// rejection, no strategies, no sanity data (SANITY_CHECK is a compile error): rough numbers and a
// smoke run; the authoritative numbers come from the in-tree opencv_perf_microdistort.

#ifndef OPENCV_MICRODISTORT_PERF_COMPAT_HPP
#define OPENCV_MICRODISTORT_PERF_COMPAT_HPP

#ifdef __OPENCV_BUILD
#  error "perf_compat.hpp is for the standalone build; OpenCV's build uses opencv2/ts.hpp"
#endif

// As ts_perf.hpp builds on ts.hpp, the shim builds on the accuracy tests' compat header
// (gtest, cvtest names in opencv_test, INSTANTIATE_TEST_CASE_P mapping).
#include "../test/ts_compat.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ostream>
#include <string>
#include <tuple>
#include <vector>

namespace perf {

using std::get; using std::make_tuple; using std::tuple; using std::tuple_size; using std::tuple_element;

// The frame sizes of ts_perf.hpp.
const static cv::Size szQVGA = cv::Size(320, 240);
const static cv::Size szVGA = cv::Size(640, 480);
const static cv::Size szSVGA = cv::Size(800, 600);
const static cv::Size szXGA = cv::Size(1024, 768);
const static cv::Size szSXGA = cv::Size(1280, 1024);
const static cv::Size szWQHD = cv::Size(2560, 1440);
const static cv::Size sznHD = cv::Size(640, 360);
const static cv::Size szqHD = cv::Size(960, 540);
const static cv::Size sz240p = szQVGA;
const static cv::Size sz720p = cv::Size(1280, 720);
const static cv::Size sz1080p = cv::Size(1920, 1080);
const static cv::Size sz1440p = szWQHD;
const static cv::Size sz2160p = cv::Size(3840, 2160);
const static cv::Size sz4320p = cv::Size(7680, 4320);
const static cv::Size sz3MP = cv::Size(2048, 1536);
const static cv::Size sz5MP = cv::Size(2592, 1944);
const static cv::Size sz2K = cv::Size(2048, 2048);
const static cv::Size szODD = cv::Size(127, 61);

//! Printable wrapper of a Mat type (prints e.g. 16SC2).
class MatType
{
public:
    MatType(int val = 0) : type_(val) {}
    operator int() const { return type_; }
private:
    int type_;
};

inline void PrintTo(const MatType& t, std::ostream* os)
{
    *os << cv::typeToString(t).substr(3);   // drop the "CV_" prefix, as ts does
}

namespace compat_detail {

struct Options
{
    unsigned minSamples = 10;
    double timeLimit = 3.0;   //!< seconds per test
    int threads = -1;         //!< < 0: OpenCV's default
};

inline Options& options() { static Options opts; return opts; }

//! The text after `prefix` if `arg` starts with it, else nullptr.
inline const char* flagValue(const char* arg, const char* prefix)
{
    const size_t len = std::strlen(prefix);
    return std::strncmp(arg, prefix, len) == 0 ? arg + len : nullptr;
}

/** Prints the name of `value` from the stringised enumerator list `names` ("A, B, C"). */
inline void printEnumName(std::ostream* os, int value, const int* values, int count, const char* names)
{
    const char* p = names;
    for (int i = 0; i < count; ++i)
    {
        while (*p == ',' || std::isspace((unsigned char)*p))
            ++p;
        const char* start = p;
        while (*p && *p != ',' && !std::isspace((unsigned char)*p))
            ++p;
        if (values[i] == value)
        {
            *os << std::string(start, p);
            return;
        }
    }
    *os << "UNKNOWN";
}

} // namespace compat_detail

/** Base fixture: sampling loop (next/startTimer/stopTimer), `declare`, the sanity flag. */
class TestBase : public ::testing::Test
{
public:
    TestBase() : declare(this) {}

    //! Parses --perf_min_samples=N, --perf_time_limit=S, --perf_threads=N; other --perf_* are ignored.
    static void Init(int argc, const char* const argv[])
    {
        compat_detail::Options& o = compat_detail::options();
        for (int i = 1; i < argc; ++i)
        {
            if (const char* v = compat_detail::flagValue(argv[i], "--perf_min_samples="))
                o.minSamples = (unsigned)std::max(1, std::atoi(v));
            else if (const char* v2 = compat_detail::flagValue(argv[i], "--perf_time_limit="))
                o.timeLimit = std::atof(v2);
            else if (const char* v3 = compat_detail::flagValue(argv[i], "--perf_threads="))
                o.threads = std::atoi(v3);
        }
    }

protected:
    enum WarmUpType
    {
        WARMUP_READ,
        WARMUP_WRITE,
        WARMUP_RNG,
        WARMUP_NONE
    };

    virtual void PerfTestBody() = 0;

    void SetUp() CV_OVERRIDE
    {
        const compat_detail::Options& o = compat_detail::options();
        if (o.threads >= 0)
            cv::setNumThreads(o.threads);
        cv::theRNG().state = 809564;   // ts's default seed: WARMUP_RNG data are the same every run
        times_.clear();
        totalTicks_ = 0;
        maxSamples_ = o.minSamples;
        runsPerSample_ = 1;
        timeLimit_ = o.timeLimit;
        verified_ = false;
    }

    void TearDown() CV_OVERRIDE
    {
        if (!HasFailure() && !IsSkipped() && !verified_)
            ADD_FAILURE() << "The test has no sanity checks: end every perf test with SANITY_CHECK_NOTHING().";
        if (times_.empty())
            return;
        std::vector<int64> sorted = times_;
        std::sort(sorted.begin(), sorted.end());
        const size_t n = sorted.size();
        const double ticks = n % 2 ? (double)sorted[n / 2] : 0.5 * ((double)sorted[n / 2 - 1] + (double)sorted[n / 2]);
        const double medianMs = 1000.0 * ticks / cv::getTickFrequency() / runsPerSample_;
        const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::printf("[ PERFSTAT ] samples=%u median=%.3f ms  %s.%s\n", (unsigned)n, medianMs,
                    info->test_suite_name(), info->name());
        std::fflush(stdout);
        RecordProperty("samples", (int)n);
        RecordProperty("median_ms", cv::format("%.4f", medianMs));
    }

    void RunPerfTestBody() { PerfTestBody(); }

    //! True while another sample is wanted (called before each sample).
    bool next()
    {
        const size_t n = times_.size();
        if (n >= maxSamples_)
            return false;
        return n == 0 || (double)totalTicks_ < timeLimit_ * cv::getTickFrequency();
    }

    bool startTimer()   // bool: used in the for-loop condition of TEST_CYCLE
    {
        startTick_ = cv::getTickCount();
        return true;
    }

    void stopTimer()
    {
        const int64 dt = cv::getTickCount() - startTick_;
        times_.push_back(dt);
        totalTicks_ += dt;
    }

    static void warmup(cv::InputOutputArray a, WarmUpType wtype = WARMUP_READ)
    {
        if (a.empty())
        {
            // As OpenCV's ts: a declared array must be allocated (an output too).
            ADD_FAILURE() << "Uninitialized input/output parameters are not allowed for performance tests";
            return;
        }
        if (a.kind() == cv::_InputArray::STD_VECTOR_MAT || a.kind() == cv::_InputArray::STD_VECTOR_VECTOR)
        {
            for (size_t i = 0; i < a.total(); ++i)
                warmupMat(a.getMat((int)i), wtype);
        }
        else
            warmupMat(a.getMat(), wtype);
    }

    /** What `declare` does: warms up the inputs/outputs and sets the sampling limits. */
    class DeclareHelper
    {
    public:
        explicit DeclareHelper(TestBase* t) : test_(t) {}

        DeclareHelper& in(cv::InputOutputArray a1, WarmUpType w = WARMUP_READ)
        { warmup(a1, w); return *this; }
        DeclareHelper& in(cv::InputOutputArray a1, cv::InputOutputArray a2, WarmUpType w = WARMUP_READ)
        { warmup(a1, w); warmup(a2, w); return *this; }
        DeclareHelper& in(cv::InputOutputArray a1, cv::InputOutputArray a2, cv::InputOutputArray a3, WarmUpType w = WARMUP_READ)
        { warmup(a1, w); warmup(a2, w); warmup(a3, w); return *this; }
        DeclareHelper& in(cv::InputOutputArray a1, cv::InputOutputArray a2, cv::InputOutputArray a3, cv::InputOutputArray a4,
                          WarmUpType w = WARMUP_READ)
        { warmup(a1, w); warmup(a2, w); warmup(a3, w); warmup(a4, w); return *this; }

        DeclareHelper& out(cv::InputOutputArray a1, WarmUpType w = WARMUP_WRITE)
        { return in(a1, w); }
        DeclareHelper& out(cv::InputOutputArray a1, cv::InputOutputArray a2, WarmUpType w = WARMUP_WRITE)
        { return in(a1, a2, w); }
        DeclareHelper& out(cv::InputOutputArray a1, cv::InputOutputArray a2, cv::InputOutputArray a3, WarmUpType w = WARMUP_WRITE)
        { return in(a1, a2, a3, w); }
        DeclareHelper& out(cv::InputOutputArray a1, cv::InputOutputArray a2, cv::InputOutputArray a3, cv::InputOutputArray a4,
                           WarmUpType w = WARMUP_WRITE)
        { return in(a1, a2, a3, a4, w); }

        //! At most n samples.
        DeclareHelper& iterations(unsigned int n)
        { test_->maxSamples_ = std::max(1u, std::min(n, compat_detail::options().minSamples)); return *this; }
        //! Time budget of the test in seconds.
        DeclareHelper& time(double timeLimitSecs) { test_->timeLimit_ = timeLimitSecs; return *this; }
        //! Calls per sample (TEST_CYCLE_MULTIRUN): the reported time is per call.
        DeclareHelper& runs(unsigned int runsNumber) { test_->runsPerSample_ = std::max(1u, runsNumber); return *this; }

    private:
        TestBase* test_;
    };

public:
    DeclareHelper declare;

    void setVerified() { verified_ = true; }

private:
    static void warmupMat(cv::Mat m, WarmUpType wtype)
    {
        if (m.dims > 2)
            m = m.reshape(0, 1);
        switch (wtype)
        {
        case WARMUP_READ:
            cv::sum(m.reshape(1));
            break;
        case WARMUP_WRITE:
            m.reshape(1).setTo(cv::Scalar::all(0));
            break;
        case WARMUP_RNG:
            if (m.depth() < CV_32F)   // integers: random bytes, as ts does
            {
                cv::Mat bytes(m.rows, (int)(m.cols * m.elemSize()), CV_8U, m.data, m.step[0]);
                cv::randu(bytes, cv::Scalar::all(0), cv::Scalar::all(256));
            }
            else
                cv::randu(m, cv::Scalar::all(-4095), cv::Scalar::all(4095));
            break;
        case WARMUP_NONE:
            break;
        }
    }

    std::vector<int64> times_;
    int64 startTick_ = 0;
    int64 totalTicks_ = 0;
    unsigned maxSamples_ = 10;
    unsigned runsPerSample_ = 1;
    double timeLimit_ = 3.0;
    bool verified_ = false;
};

template<typename T> class TestBaseWithParam : public TestBase, public ::testing::WithParamInterface<T> {};

} // namespace perf

namespace cv {
//! Sizes print as WxH in test names, as with ts.
inline void PrintTo(const Size& sz, std::ostream* os) { *os << sz.width << "x" << sz.height; }
} // namespace cv

/** Printable int wrapper: CV_ENUM(MapType, CV_16SC2, CV_32FC1) gives MapType::all() for Combine(). */
#define CV_ENUM(class_name, ...) \
    namespace { \
    using namespace cv; \
    struct class_name \
    { \
        class_name(int val = 0) : val_(val) {} \
        operator int() const { return val_; } \
        void PrintTo(std::ostream* os) const \
        { \
            const int vals[] = { __VA_ARGS__ }; \
            ::perf::compat_detail::printEnumName(os, val_, vals, (int)(sizeof(vals) / sizeof(vals[0])), #__VA_ARGS__); \
        } \
        static ::testing::internal::ParamGenerator<class_name> all() \
        { \
            const class_name vals[] = { __VA_ARGS__ }; \
            return ::testing::ValuesIn(vals); \
        } \
    private: \
        int val_; \
    }; \
    inline void PrintTo(const class_name& t, std::ostream* os) { t.PrintTo(os); } \
    }

// PERF_TEST: the body is PerfTestBody() of a per-test subclass of perf::TestBase, as in ts; the
// gtest type id is perf::TestBase's for all of them so several tests may share a suite name.
#define PERF_TEST(test_case_name, test_name) \
    class test_case_name##_##test_name##_PerfBase : public ::perf::TestBase \
    { \
    protected: \
        void PerfTestBody() CV_OVERRIDE; \
    }; \
    GTEST_TEST_(test_case_name, test_name, test_case_name##_##test_name##_PerfBase, \
                ::testing::internal::GetTypeId< ::perf::TestBase>()) { RunPerfTestBody(); } \
    void test_case_name##_##test_name##_PerfBase::PerfTestBody()

// PERF_TEST_P instantiates itself (no prefix), as ts does: names read fixture_name.name/N.
#define PERF_TEST_P(fixture, name, params) \
    class fixture##_##name : public fixture \
    { \
    public: \
        fixture##_##name() {} \
    protected: \
        void PerfTestBody() CV_OVERRIDE; \
    }; \
    TEST_P(fixture##_##name, name) { RunPerfTestBody(); } \
    INSTANTIATE_TEST_SUITE_P(, fixture##_##name, params); \
    void fixture##_##name::PerfTestBody()

#define TEST_CYCLE_N(n) for (declare.iterations(n); next() && startTimer(); stopTimer())
#define TEST_CYCLE() for (; next() && startTimer(); stopTimer())
#define TEST_CYCLE_MULTIRUN(runsNum) \
    for (declare.runs(runsNum); next() && startTimer(); stopTimer()) for (int r = 0; r < runsNum; ++r)

#define SANITY_CHECK_NOTHING() this->setVerified()
#define SANITY_CHECK(...) \
    static_assert(sizeof(#__VA_ARGS__) == 0, "SANITY_CHECK needs opencv_extra's sanity data: use SANITY_CHECK_NOTHING()")

#define CV_PERF_TEST_MAIN(modulename, ...) \
    int main(int argc, char** argv) \
    { \
        ::perf::TestBase::Init(argc, argv); \
        ::testing::InitGoogleTest(&argc, argv); \
        __VA_ARGS__; \
        return RUN_ALL_TESTS(); \
    }

#endif // OPENCV_MICRODISTORT_PERF_COMPAT_HPP
