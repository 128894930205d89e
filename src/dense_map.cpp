// This file is part of OpenCV project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution and at http://opencv.org/license.html.

#include "precomp.hpp"
#include "dense_map.hpp"
#include "new_projection.hpp"
#include "batch_eval.hpp"
#include "map_compute.hpp"

#include <memory>

namespace cv {
namespace microdistort {
namespace detail {

namespace {

/** Source coordinate of output pixels without an ideal point: far outside any image, so that remap
    uses its border, and still representable after the CV_16SC2 encoding saturates it. */
const double kNoSource = -1e6;

/** Lattice cells from 256 px down to 8 px (powers of two: t = k / h is exact in float, and every
    cell holds whole SIMD vectors of up to 8 floats). */
const int kCoarsestShift = 8;
const int kFinestShift = 3;

/** 2^-s for the cell sizes 2^s: ty by a multiplication (exact) rather than a division. */
const double kInvCell[kCoarsestShift + 1] = { 1.0,       1.0 / 2,  1.0 / 4,   1.0 / 8,  1.0 / 16,
                                               1.0 / 32,  1.0 / 64, 1.0 / 128, 1.0 / 256 };

/** The map is built in stripes, rows of top-level cells, each with its own lattice and its own
    choice between the lattice and exact evaluation: the top cell shrinks (not below 32 px) until
    the image holds this many stripes, so that the threads share the work and each stripe's working
    memory is small. */
const int kMinStripes = 8;
const int kMinStripeShift = 5;

/** Maps of at least this size (bytes) are written with non-temporal stores: they exceed the
    caches, so filling cache lines before overwriting them only costs memory bandwidth. */
const size_t kStreamMinBytes = (size_t)8 << 20;

/** An affine newProjection that moves no image corner by more than this (px) keeps the pixel
    itself as the base of the interpolation (float arithmetic); farther, the exact ideal point is
    the base (float64), so the float rounding of the interpolated part stays ~1e-6 px. */
const double kFloatBaseMaxShiftPx = 32;

/** How output pixels map to the ideal frame and what the interpolated part is relative to. */
struct Geometry
{
    Matx33d Pinv;
    bool idealBase = false;   //!< base = exact ideal point u(q); otherwise base = q

    Point2d base(double x, double y, const Point2d& u) const { return idealBase ? u : Point2d(x, y); }
};

/** Whether every node of a lattice of step 2^shift has an ideal point on the same side of the
    horizon of P (w has one sign on the node box; w is affine in q, so its corners decide). */
bool latticeAvoidsHorizon(const Matx33d& Pinv, Size size, int shift)
{
    const double h = 1 << shift;
    const double x0 = -h, y0 = -h, x1 = (latticeCells(size.width, shift) + 1) * h, y1 = (latticeCells(size.height, shift) + 1) * h;
    int pos = 0, neg = 0;
    for (int k = 0; k < 4; k++)
    {
        const double x = k & 1 ? x1 : x0, y = k & 2 ? y1 : y0;
        const double w = Pinv(2, 0) * x + Pinv(2, 1) * y + Pinv(2, 2);
        pos += w > 0;
        neg += w < 0;
    }
    return pos == 4 || neg == 4;
}

/** The output rows of stripe k, the cell row k of size 2^top; the last stripe also holds the last
    row of the image when it lies on the lower edge of the last cell row. */
Range stripeRows(Size size, int top, int k)
{
    const int last = latticeCells(size.height, top) - 1;
    return Range(k << top, k == last ? size.height : (k + 1) << top);
}

/** Node blocks of the level grids (2 x 16 x 16 doubles each), kept while a thread builds one
    stripe after another: a stripe's working memory is then allocated, and first touched, once
    per thread rather than once per stripe. */
class BlockPool
{
public:
    enum { BLOCK_DOUBLES = 2 * 16 * 16 };
    /** A block filled with NaN (not thread-safe). */
    double* acquire()
    {
        if (used_ == blocks_.size())
            blocks_.emplace_back(new double[BLOCK_DOUBLES]);
        double* b = blocks_[used_++].get();
        std::fill(b, b + BLOCK_DOUBLES, std::numeric_limits<double>::quiet_NaN());
        return b;
    }
    /** Makes every block available again. */
    void releaseAll() { used_ = 0; }

private:
    std::vector<std::unique_ptr<double[]> > blocks_;
    size_t used_ = 0;
};

/** Exact G = D(u(q)) - base(q) at the nodes q = (i h, j h), i = -1..nx+1, of node rows
    j = jFirst..jLast of one level (h = 2^shift; nx, ny cells cover the image; the outer ring gives
    every cell a centred 4 x 4 stencil). Nodes are evaluated on demand and stored in blocks of
    16 x 16 nodes taken from the pool when first touched, so that fine levels used around a few
    points stay small. A node holds NaN until requested, +inf while queued for evaluation. */
struct LevelGrid
{
    enum { BLOCK_SHIFT = 4, BLOCK = 1 << BLOCK_SHIFT };
    static_assert(BlockPool::BLOCK_DOUBLES == 2 * BLOCK * BLOCK, "a pool block holds one block of nodes");
    int nx = 0, ny = 0;

    bool ready() const { return !blocks_.empty(); }
    void init(Size size, int s, int jFirst, int jLast, BlockPool* pool)
    {
        nx = latticeCells(size.width, s);
        ny = latticeCells(size.height, s);
        jFirst_ = jFirst;
        jLast_ = jLast;
        pool_ = pool;
        blockCols_ = (nx + 3 + BLOCK - 1) >> BLOCK_SHIFT;
        blocks_.assign((size_t)blockCols_ * ((jLast - jFirst + BLOCK) >> BLOCK_SHIFT), nullptr);
    }
    /** Forgets the nodes (their blocks go back with the pool's releaseAll()). */
    void clear()
    {
        blocks_.clear();
        jFirst_ = 0;
        jLast_ = -1;
    }
    /** The node, taking its block from the pool (not thread-safe); j must be one of the grid's rows. */
    double* node(int i, int j)
    {
        CV_DbgAssert(j >= jFirst_ && j <= jLast_);
        double*& b = blocks_[blockIndex(i, j)];
        if (!b)
            b = pool_->acquire();
        return b + offset(i, j);
    }
    /** The node if its row is in the grid and its block exists, else null. */
    const double* find(int i, int j) const
    {
        if (j < jFirst_ || j > jLast_)
            return nullptr;
        const double* b = blocks_[blockIndex(i, j)];
        return b ? b + offset(i, j) : nullptr;
    }
    bool has(int i, int j) const
    {
        const double* g = find(i, j);
        return g && std::isfinite(g[0]);
    }

private:
    size_t blockIndex(int i, int j) const { return (size_t)((j - jFirst_) >> BLOCK_SHIFT) * blockCols_ + ((i + 1) >> BLOCK_SHIFT); }
    size_t offset(int i, int j) const { return 2 * ((size_t)((j - jFirst_) & (BLOCK - 1)) * BLOCK + ((i + 1) & (BLOCK - 1))); }

    int blockCols_ = 0, jFirst_ = 0, jLast_ = -1;
    BlockPool* pool_ = nullptr;
    std::vector<double*> blocks_;
};

/** A cell of the adaptive lattice that interpolates: the bicubic in (tx, ty) in [0, 1]^2 of both
    displacement components, T[l][4 c + k] the coefficient of tx^k ty^l of component c (float: the
    row polynomials are evaluated in float anyway, and half the storage keeps the lattice small;
    ty-major, so that the 8 row coefficients of a row come from one vectorisable loop), and the
    whole pixels K taken out of the constant terms (CellPoly::K). */
struct Leaf
{
    float T[4][8];
    float K[2];   //!< CellPoly::K
};

/** Leaves in chunks of 256: appending never moves the stored ones (a growing vector would copy
    them, and touch fresh memory, once per doubling); clear() keeps the chunks for the next stripe. */
class LeafStore
{
public:
    enum { CHUNK_SHIFT = 8, CHUNK = 1 << CHUNK_SHIFT };
    size_t size() const { return size_; }
    /** Appends one leaf, to be filled through operator[] (not thread-safe; filling is). */
    void grow()
    {
        if ((size_ >> CHUNK_SHIFT) == chunks_.size())
            chunks_.emplace_back(new Leaf[CHUNK]);   // default-initialised: every leaf is written before it is read
        size_++;
    }
    void clear() { size_ = 0; }
    Leaf& operator[](size_t i) { return chunks_[i >> CHUNK_SHIFT][i & (CHUNK - 1)]; }
    const Leaf& operator[](size_t i) const { return chunks_[i >> CHUNK_SHIFT][i & (CHUNK - 1)]; }

private:
    std::vector<std::unique_ptr<Leaf[]> > chunks_;
    size_t size_ = 0;
};

/** The segments of one band of output rows: rows with the same y >> kFinestShift cross the same
    cells, so only the coefficients change from row to row. A segment is a whole cell (the last one
    ends at the end of the row, possibly one pixel past its cell). */
struct RowLayout
{
    int band = -1;                 //!< y >> kFinestShift of the rows it holds, -1 = none yet
    int numSegments = 0;
    std::vector<int> segStart;     //!< numSegments + 1 entries, the last = width
    std::vector<int> segShift;     //!< log2 of each segment's cell size
    std::vector<const float*> segT;  //!< the leaf's coefficients (Leaf::T), or null for a cell evaluated exactly
    std::vector<float> segK;       //!< 2 per segment: the leaf's whole pixels (Leaf::K), 0 for an exact cell
    std::vector<int> segRow;       //!< cell row of the segment at its level (for ty)
    std::vector<int> exactSeg;     //!< indices of the exact segments
    std::vector<double> segTy;     //!< ty of each segment at the current row
    std::vector<float> coef;       //!< 8 per segment: gx0..gx3, gy0..gy3 at the current row

    void reserve(size_t maxSegments)
    {
        segStart.resize(maxSegments + 1);
        segShift.resize(maxSegments);
        segT.resize(maxSegments);
        segK.resize(2 * maxSegments);
        segRow.resize(maxSegments);
        segTy.resize(maxSegments);
        exactSeg.reserve(maxSegments);
        coef.resize(8 * maxSegments);
    }
};

/** The bicubic of one cell in double, while the lattice is built. */
struct CellPoly
{
    /** Whole pixels of the constant term, taken out of A[c][0][0]: the map adds them to the base
        exactly, so that a large displacement (a strong distortion moves the corners by hundreds
        of px) costs no float rounding beyond the final one. */
    double K[2] = { 0, 0 };
    double A[2][4][4];
    double coefSum = 0;    //!< max over components of sum |A|: bounds the float rounding of the row polynomials

    double value(int c, double tx, double ty) const
    {
        double v = 0;
        for (int k = 3; k >= 0; k--)
        {
            const double* a = A[c][k];
            v = v * tx + (a[0] + ty * (a[1] + ty * (a[2] + ty * a[3])));
        }
        return K[c] + v;
    }
};

/** Power basis of the cubic through the values at t = -1, 0, 1, 2: c_k = sum_a kPow[k][a] v_a. */
const double kPow[4][4] = { { 0, 1, 0, 0 },
                            { -1.0 / 3, -0.5, 1, -1.0 / 6 },
                            { 0.5, -1, 0.5, 0 },
                            { -1.0 / 6, 0.5, -0.5, 1.0 / 6 } };

/** Quadtree of lattice cells over one stripe of the map (a row of cells of the top size, at most
    2^kCoarsestShift px, down to 2^kFinestShift px). A cell whose
    interpolation error, checked against exact evaluation at its centre and its four edge
    midpoints (nodes of the level below) and at the kernel centres inside it, fits the budget is a
    leaf; otherwise it is split into its four children; a cell of the finest size that still fails
    is evaluated exactly. For a smooth field the leading error term of the tensor-product cubic is a
    sum of two 1-D terms (t + 1) t (t - 1) (t - 2) f^(4) / 24, whose extremes over the cell are at
    exactly the regular check points; within a few cells of a thin-plate centre higher terms
    matter and the error between the samples was measured up to 1.5 times the sampled one, which
    MAP_SAMPLE_SAFETY covers. Adjacent leaves of different sizes may differ on their common edge by
    up to twice the bound. Memory: the node blocks touched, one Leaf per leaf and 4 ints per split
    cell; requests are evaluated in batches of at most kMaxQueue nodes. A stripe's tree depends only
    on the model and on its own nodes, so the stripes are independent. */
class AdaptiveLattice
{
public:
    /** Builds the tree of stripe `stripe` (cell row of size 2^top, its rows stripeRows(size, top,
        stripe)), reusing the memory of the previous build; false when exact per-pixel evaluation
        costs no more. */
    bool build(const BatchModel& bm, const DistortionModel& model, const Geometry& geo, Size size, double tolPx,
               int top, int stripe);

    /** The segments of output row y of the stripe (the same for every row of its band y >> kFinestShift). */
    void layoutRow(int y, int width, RowLayout& layout) const;

    /** The 8 row-polynomial coefficients of every segment of the layout at row y (zero for the
        segments evaluated exactly). */
    void rowCoefficients(int y, RowLayout& layout) const;

    /** Statistics of the built tree. */
    MapBuildInfo info() const { return info_; }

private:
    /** Cell states in cells_: a leaf index (>= 0), or one of these; a split cell holds
        SPLIT_BASE - b, its children (row-major 2 x 2) being cells_[b .. b + 3]. */
    enum { NOT_A_CELL = -1, EXACT = -2, SPLIT_BASE = -3 };
    enum { kMaxQueue = 4096 };
    /** A cell to decide at the current level and its slot in cells_. */
    struct Active
    {
        int ci, cj, slot;
    };
    /** Index of level s in grids_ and prevGrids_. */
    static size_t levelIndex(int s) { return (size_t)(s - (kFinestShift - 1)); }
    LevelGrid& grid(int s) { return grids_[levelIndex(s)]; }
    const LevelGrid& grid(int s) const { return grids_[levelIndex(s)]; }
    /** Queues a node for evaluateRequested() unless known or queued. */
    void request(int s, int i, int j)
    {
        LevelGrid& L = grid(s);
        if (!L.ready())
            initGrid(s);
        double* g = L.node(i, j);
        if (cvIsNaN(g[0]))
        {
            g[0] = std::numeric_limits<double>::infinity();
            queue_.push_back(Point3i(i, j, s));
            if (queue_.size() >= (size_t)kMaxQueue)
                evaluateRequested();
        }
    }
    void evaluateRequested();
    /** Allocates level s for the node rows the stripe's cells use (their stencils and check points). */
    void initGrid(int s);
    /** Requests the 4 x 4 stencils of the active cells of level s and their check points. */
    void requestLevel(int s, const std::vector<Active>& active);
    /** Per active cell of level s, its largest sampled error (err) and, when it fits the budget,
        the index of the leaf appended for it (leafIndex, else -1). */
    void checkLevel(int s, const std::vector<Active>& active, const std::vector<int>& sampleCell,
                    std::vector<double>& err, std::vector<int>& leafIndex);
    /** Records the leaves of level s, marks the cells of the finest level that failed as exact,
        splits the others into their children (next) and moves the singular samples into them. */
    void splitLevel(int s, const std::vector<Active>& active, const std::vector<double>& err,
                    const std::vector<int>& leafIndex, std::vector<int>& sampleCell, std::vector<Active>& next);
    void stencil(int s, int ci, int cj, double G[4][4][2]) const;
    void cellPoly(int s, int ci, int cj, CellPoly& p) const;
    double checkError(int s, int ci, int cj) const;
    void addSingularSamples(const BatchModel& bm, const DistortionModel& model, Size size);
    double threshold(double coefSum) const;
    void emit(int s, int ci, int cj, int cell, int y, RowLayout& layout) const;

    const BatchModel* bm_ = nullptr;
    const Geometry* geo_ = nullptr;
    Size size_;
    int top_ = kCoarsestShift;
    int stripe_ = 0;                   //!< cell row of the top level
    BlockPool pool_;                   //!< the node blocks of grids_
    std::vector<LevelGrid> grids_;     //!< levels kFinestShift - 1 .. top_
    BlockPool prevPool_;               //!< the node blocks of prevGrids_
    std::vector<LevelGrid> prevGrids_; //!< the levels of the stripe above when it was the last one built, else empty
    int builtStripe_ = -1;
    std::vector<int> cells_;           //!< the stripe's cells of the top level, then the children of split cells
    LeafStore leaves_;
    double tol_ = MAP_INTERP_TOL_PX;
    MapBuildInfo info_;
    size_t evaluations_ = 0;           //!< nodes and samples the stripe needs, evaluated or reused
    size_t reused_ = 0;                //!< nodes copied from prevGrids_
    std::vector<Point2d> singularQ_;   //!< output pixels where the kernels are not smooth (clamped to the image)
    std::vector<Vec2d> singularG_;     //!< exact G there
    std::vector<Point3i> queue_;       //!< requested nodes (i, j, level)
};

/** Evaluates every requested node not known yet; a node at the position of a known node of a
    coarser level (both indices even), or known to the stripe built just before, is copied. */
void AdaptiveLattice::evaluateRequested()
{
    struct Task { int s, i, j; double* g; };
    std::vector<Task> tasks;
    tasks.reserve(queue_.size());
    for (const Point3i& q : queue_)
    {
        double* g = grid(q.z).node(q.x, q.y);
        // The same position on a coarser level (both indices even) may be known already.
        int t = q.z, a = q.x, b = q.y;
        while (t < top_ && a % 2 == 0 && b % 2 == 0 && !grid(t).has(a, b))
        {
            a /= 2;
            b /= 2;
            t++;
        }
        if (grid(t).has(a, b))
        {
            g[0] = grid(t).find(a, b)[0];
            g[1] = grid(t).find(a, b)[1];
            continue;
        }
        // The rows next to the previous stripe: counted as evaluations, so that the choice of
        // the exact path does not depend on which stripe a thread built before.
        const double* p = prevGrids_.empty() ? nullptr : prevGrids_[levelIndex(q.z)].find(q.x, q.y);
        if (p && std::isfinite(p[0]))
        {
            g[0] = p[0];
            g[1] = p[1];
            reused_++;
            evaluations_++;
            continue;
        }
        tasks.push_back(Task{ q.z, q.x, q.y, g });
    }
    queue_.clear();
    const int chunk = 128;
    double ux[chunk], uy[chunk], bx[chunk], by[chunk], dx[chunk], dy[chunk];
    for (int t0 = 0; t0 < (int)tasks.size(); t0 += chunk)
    {
        const int n = std::min((int)tasks.size() - t0, chunk);
        for (int k = 0; k < n; k++)
        {
            const Task& t = tasks[t0 + k];
            const double x = (double)t.i * (1 << t.s), y = (double)t.j * (1 << t.s);
            Point2d u;
            outputToIdeal(geo_->Pinv, x, y, u);   // latticeAvoidsHorizon() holds
            const Point2d b = geo_->base(x, y, u);
            ux[k] = u.x; uy[k] = u.y; bx[k] = b.x; by[k] = b.y;
        }
        evalForwardBatch(*bm_, ux, uy, n, dx, dy, nullptr);
        for (int k = 0; k < n; k++)
        {
            tasks[t0 + k].g[0] = dx[k] - bx[k];
            tasks[t0 + k].g[1] = dy[k] - by[k];
        }
    }
    evaluations_ += tasks.size();
}

/** The 4 x 4 node stencil of cell (ci, cj) of level s: G[b][a] = node (ci - 1 + a, cj - 1 + b). */
void AdaptiveLattice::stencil(int s, int ci, int cj, double G[4][4][2]) const
{
    const LevelGrid& L = grid(s);
    for (int b = 0; b < 4; b++)
    {
        const double* g = L.find(ci - 1, cj - 1 + b);
        // The row's nodes are consecutive when they lie in one block.
        const bool oneBlock = ((ci & (LevelGrid::BLOCK - 1)) <= LevelGrid::BLOCK - 4);
        for (int a = 0; a < 4; a++)
        {
            const double* n = oneBlock ? g + 2 * a : L.find(ci - 1 + a, cj - 1 + b);
            G[b][a][0] = n[0];
            G[b][a][1] = n[1];
        }
    }
}

/** Power basis c of the cubic through the values v at t = -1, 0, 1, 2 (c_k = sum_a kPow[k][a] v_a,
    the zero and unit weights left out), the values `stride` apart. */
inline void cubicThrough(const double* v, int stride, double c[4])
{
    const double v0 = v[0], v1 = v[stride], v2 = v[2 * stride], v3 = v[3 * stride];
    c[0] = v1;
    c[1] = kPow[1][0] * v0 + kPow[1][1] * v1 + v2 + kPow[1][3] * v3;
    c[2] = kPow[2][0] * v0 + kPow[2][1] * v1 + kPow[2][2] * v2;
    c[3] = kPow[3][0] * v0 + kPow[3][1] * v1 + kPow[3][2] * v2 + kPow[3][3] * v3;
}

/** The bicubic of cell (ci, cj) of level s from its 4 x 4 node stencil. */
void AdaptiveLattice::cellPoly(int s, int ci, int cj, CellPoly& p) const
{
    double G[4][4][2];
    stencil(s, ci, cj, G);
    p.coefSum = 0;
    for (int c = 0; c < 2; c++)
    {
        double H[4][4];   // H[b][k]: coefficient of tx^k along stencil row b
        for (int b = 0; b < 4; b++)
            cubicThrough(&G[b][0][c], 2, H[b]);
        for (int k = 0; k < 4; k++)
            cubicThrough(&H[0][k], 4, p.A[c][k]);
        // Whole pixels are exact in float while the base plus them stays below 2^24.
        p.K[c] = std::abs(p.A[c][0][0]) < (1 << 22) ? std::round(p.A[c][0][0]) : 0.0;
        p.A[c][0][0] -= p.K[c];
        double sum = 0;
        for (int k = 0; k < 4; k++)
            for (int l = 0; l < 4; l++)
                sum += std::abs(p.A[c][k][l]);
        p.coefSum = std::max(p.coefSum, sum);
    }
}

/** Largest error of the cell's bicubic at its centre and edge midpoints (nodes of level s - 1),
    from the stencil directly: at t = 1/2 the cubic through t = -1, 0, 1, 2 weighs the nodes
    (-1, 9, 9, -1) / 16, and at t = 0 and 1 it is the node itself. */
double AdaptiveLattice::checkError(int s, int ci, int cj) const
{
    const LevelGrid& F = grid(s - 1);
    double G[4][4][2];
    stencil(s, ci, cj, G);
    const double w[4] = { -1.0 / 16, 9.0 / 16, 9.0 / 16, -1.0 / 16 };
    double row[4][2] = {}, col[2][2] = {};   // halfway along stencil rows b; down stencil columns 1, 2
    for (int b = 0; b < 4; b++)
        for (int a = 0; a < 4; a++)
            for (int c = 0; c < 2; c++)
            {
                row[b][c] += w[a] * G[b][a][c];
                if (a == 1 || a == 2)
                    col[a - 1][c] += w[b] * G[b][a][c];
            }
    double interp[5][2];   // at the half-cell positions (1, 0), (0, 1), (1, 1), (2, 1), (1, 2)
    for (int c = 0; c < 2; c++)
    {
        interp[0][c] = row[1][c];
        interp[1][c] = col[0][c];
        interp[2][c] = w[0] * row[0][c] + w[1] * row[1][c] + w[2] * row[2][c] + w[3] * row[3][c];
        interp[3][c] = col[1][c];
        interp[4][c] = row[2][c];
    }
    static const int kSamples[5][2] = { { 1, 0 }, { 0, 1 }, { 1, 1 }, { 2, 1 }, { 1, 2 } };   // in half cells
    double err = 0;
    for (int k = 0; k < 5; k++)
    {
        const double* e = F.find(2 * ci + kSamples[k][0], 2 * cj + kSamples[k][1]);
        const double ex = interp[k][0] - e[0], ey = interp[k][1] - e[1];
        err = std::max(err, std::sqrt(ex * ex + ey * ey));
    }
    return err;
}

/** Largest sampled error a leaf with coefficient sum coefSum may have: MAP_SAMPLE_SAFETY times
    what the tolerance leaves after the float rounding of the row polynomial (its coefficients
    stored as float, the row coefficients rounded to float and three Horner steps: under eleven
    half ulps of the coefficient sum). The final rounding of the result to float is outside the
    tolerance, as for exact evaluation. */
double AdaptiveLattice::threshold(double coefSum) const
{
    return MAP_SAMPLE_SAFETY * (tol_ - 11 * coefSum * (1.0 / (1 << 24)));
}

/** Exact samples at the lattice centres of kernels that are not smooth at r = 0 (thin plate,
    r^2 log r, has log-divergent second derivatives; cubic, linear and quintic lose a derivative
    there): next to them the interpolation error is largest wherever the centre lies in the cell,
    not at the regular check points. Centres outside the image are checked at the nearest pixel. */
void AdaptiveLattice::addSingularSamples(const BatchModel& bm, const DistortionModel& model, Size size)
{
    singularQ_.clear();
    singularG_.clear();
    const Range rows = stripeRows(size, top_, stripe_);
    if (model.asymKernel != RBF_THIN_PLATE && model.asymKernel != RBF_CUBIC &&
        model.asymKernel != RBF_LINEAR && model.asymKernel != RBF_QUINTIC)
        return;
    const Matx33d P = geo_->Pinv.inv();
    std::vector<double> ux, uy, bx, by;
    for (const Point2d& c : model.controlPoints)
    {
        const Vec3d q = P * Vec3d(model.origin.x + c.x * model.scale, model.origin.y + c.y * model.scale, 1.0);
        if (!(q[2] != 0))
            continue;
        const Point2d qc(std::min(std::max(q[0] / q[2], 0.0), size.width - 1.0),
                         std::min(std::max(q[1] / q[2], 0.0), size.height - 1.0));
        if (qc.y < rows.start || qc.y >= rows.end)
            continue;   // checked by the stripe that holds it
        Point2d u;
        if (!outputToIdeal(geo_->Pinv, qc.x, qc.y, u))
            continue;
        const Point2d b = geo_->base(qc.x, qc.y, u);
        singularQ_.push_back(qc);
        ux.push_back(u.x); uy.push_back(u.y); bx.push_back(b.x); by.push_back(b.y);
    }
    const int n = (int)singularQ_.size();
    if (n == 0)
        return;
    std::vector<double> dx(n), dy(n);
    evalForwardBatch(bm, ux.data(), uy.data(), n, dx.data(), dy.data(), nullptr);
    for (int k = 0; k < n; k++)
        singularG_.push_back(Vec2d(dx[k] - bx[k], dy[k] - by[k]));
}

void AdaptiveLattice::initGrid(int s)
{
    const int ny = latticeCells(size_.height, s);
    const int c0 = stripe_ << (top_ - s), c1 = std::min(ny, (stripe_ + 1) << (top_ - s));
    grid(s).init(size_, s, c0 - 1, c1 + 1, &pool_);
}

void AdaptiveLattice::requestLevel(int s, const std::vector<Active>& active)
{
    if (!grid(s).ready())
        initGrid(s);
    // Siblings (consecutive cells of one 2 x 2 block, a rectangle) share most of their stencils
    // and check points: the union of theirs is requested once.
    for (size_t g = 0; g < active.size();)
    {
        int c0 = active[g].ci, c1 = c0, r0 = active[g].cj, r1 = r0;
        size_t e = g + 1;
        for (; e < active.size() && (active[e].ci >> 1) == (active[g].ci >> 1) &&
               (active[e].cj >> 1) == (active[g].cj >> 1); e++)
        {
            c0 = std::min(c0, active[e].ci);
            c1 = std::max(c1, active[e].ci);
            r0 = std::min(r0, active[e].cj);
            r1 = std::max(r1, active[e].cj);
        }
        if ((size_t)((c1 - c0 + 1) * (r1 - r0 + 1)) != e - g)
        {
            e = g + 1;   // not a rectangle: this cell alone
            c1 = c0 = active[g].ci;
            r1 = r0 = active[g].cj;
        }
        for (int j = r0 - 1; j <= r1 + 2; j++)
            for (int i = c0 - 1; i <= c1 + 2; i++)
                request(s, i, j);
        for (int j = 2 * r0; j <= 2 * r1 + 2; j++)
            for (int i = 2 * c0; i <= 2 * c1 + 2; i++)
                if ((i & 1) || (j & 1))   // the centres and the edge midpoints
                    request(s - 1, i, j);
        g = e;
    }
    evaluateRequested();
}

void AdaptiveLattice::checkLevel(int s, const std::vector<Active>& active, const std::vector<int>& sampleCell,
                                 std::vector<double>& err, std::vector<int>& leafIndex)
{
    err.assign(active.size(), 0.0);   // at the singular samples, then at the check points
    leafIndex.assign(active.size(), -1);
    const double h = 1 << s;
    for (size_t k = 0; k < singularQ_.size(); k++)
    {
        if (sampleCell[k] < 0)
            continue;
        const Active& c = active[sampleCell[k]];
        CellPoly p;
        cellPoly(s, c.ci, c.cj, p);
        const double tx = singularQ_[k].x / h - c.ci, ty = singularQ_[k].y / h - c.cj;
        const double ex = p.value(0, tx, ty) - singularG_[k][0], ey = p.value(1, tx, ty) - singularG_[k][1];
        err[sampleCell[k]] = std::max(err[sampleCell[k]], std::sqrt(ex * ex + ey * ey));
    }
    // A cell is a leaf when its check points fit the budget left by the rounding of its bicubic
    // (the bicubic is formed only for the cells that fit the budget without it).
    for (size_t a = 0; a < active.size(); a++)
    {
        const Active& c = active[a];
        err[a] = std::max(err[a], checkError(s, c.ci, c.cj));
        if (!(err[a] <= threshold(0)))
            continue;
        CellPoly p;
        cellPoly(s, c.ci, c.cj, p);
        if (!(err[a] <= threshold(p.coefSum)))
            continue;
        leafIndex[a] = (int)leaves_.size();
        leaves_.grow();
        Leaf& leaf = leaves_[(size_t)leafIndex[a]];
        for (int m = 0; m < 2; m++)
        {
            leaf.K[m] = (float)p.K[m];
            for (int k = 0; k < 4; k++)
                for (int l = 0; l < 4; l++)
                    leaf.T[l][4 * m + k] = (float)p.A[m][k][l];
        }
    }
}

void AdaptiveLattice::splitLevel(int s, const std::vector<Active>& active, const std::vector<double>& err,
                                 const std::vector<int>& leafIndex, std::vector<int>& sampleCell,
                                 std::vector<Active>& next)
{
    next.clear();
    std::vector<int> childIndex(active.size(), -1);   // first index in `next` of a split cell's children
    for (size_t a = 0; a < active.size(); a++)
    {
        const Active& c = active[a];
        if (leafIndex[a] >= 0)
        {
            cells_[c.slot] = leafIndex[a];
            info_.leaves++;
            info_.worstSampledError = std::max(info_.worstSampledError, err[a]);
            info_.coarsestCell = std::max(info_.coarsestCell, 1 << s);
            info_.finestCell = 1 << s;
            continue;
        }
        if (s == kFinestShift)
        {
            cells_[c.slot] = EXACT;   // a cell of the finest size still fails
            info_.exactCells++;
            continue;
        }
        const int base = (int)cells_.size();
        cells_.resize(cells_.size() + 4, (int)NOT_A_CELL);
        cells_[c.slot] = SPLIT_BASE - base;
        childIndex[a] = (int)next.size();
        const LevelGrid& F = grid(s - 1);
        for (int b = 0; b < 2; b++)
            for (int i = 0; i < 2; i++)
                if (2 * c.ci + i < F.nx && 2 * c.cj + b < F.ny)
                    next.push_back(Active{ 2 * c.ci + i, 2 * c.cj + b, base + 2 * b + i });
    }
    const double hc = 0.5 * (1 << s);
    for (size_t k = 0; k < singularQ_.size(); k++)
    {
        const int a = sampleCell[k];
        sampleCell[k] = -1;
        if (a < 0 || childIndex[a] < 0)
            continue;
        const int ci = std::min((int)(singularQ_[k].x / hc), grid(s - 1).nx - 1);
        const int cj = std::min((int)(singularQ_[k].y / hc), grid(s - 1).ny - 1);
        for (int n = childIndex[a]; n < (int)next.size() && n < childIndex[a] + 4; n++)
            if (next[n].ci == ci && next[n].cj == cj)
                sampleCell[k] = n;
    }
}

bool AdaptiveLattice::build(const BatchModel& bm, const DistortionModel& model, const Geometry& geo, Size size,
                            double tolPx, int top, int stripe)
{
    tol_ = tolPx;
    bm_ = &bm;
    geo_ = &geo;
    size_ = size;
    top_ = top;
    stripe_ = stripe;
    // A lattice builds one stripe after another: everything but the memory starts afresh, and the
    // nodes the stripe shares with the one above are copied when that was built just before.
    if (builtStripe_ >= 0 && builtStripe_ == stripe - 1)
    {
        std::swap(pool_, prevPool_);
        grids_.swap(prevGrids_);
    }
    else
    {
        prevGrids_.clear();
    }
    builtStripe_ = stripe;
    reused_ = 0;
    pool_.releaseAll();
    grids_.resize(top_ - kFinestShift + 2);
    for (LevelGrid& g : grids_)
        g.clear();
    leaves_.clear();
    queue_.clear();
    info_ = MapBuildInfo();

    addSingularSamples(bm, model, size);
    const Range rows = stripeRows(size, top_, stripe_);
    const size_t pixels = (size_t)size.width * rows.size();
    evaluations_ = singularQ_.size();
    initGrid(top_);
    const int nx = grid(top_).nx;
    std::vector<Active> active, next;
    cells_.assign((size_t)nx, (int)NOT_A_CELL);
    for (int ci = 0; ci < nx; ci++)
        active.push_back(Active{ ci, stripe_, ci });
    // Per singular sample, the index in `active` of the cell holding it (-1: none, or a leaf above).
    std::vector<int> sampleCell(singularQ_.size());
    for (size_t k = 0; k < singularQ_.size(); k++)
        sampleCell[k] = std::min((int)(singularQ_[k].x / (1 << top_)), nx - 1);
    std::vector<double> err;
    std::vector<int> leafIndex;
    for (int s = top_; !active.empty(); s--)
    {
        requestLevel(s, active);
        if (evaluations_ >= pixels)
            return false;   // exact evaluation costs no more
        checkLevel(s, active, sampleCell, err, leafIndex);
        splitLevel(s, active, err, leafIndex, sampleCell, next);
        active.swap(next);
    }
    info_.lattice = true;
    const size_t exactPixels = (size_t)info_.exactCells << (2 * kFinestShift);
    info_.evaluations = evaluations_ - reused_ + exactPixels;
    return evaluations_ + exactPixels < pixels;
}

/** Appends the segments of row y inside cell `cell` (column ci, row cj of level s), descending
    into split cells. Rows are clamped per level as the cells are (the last row of the image may lie
    on the lower edge of the last cell row). */
void AdaptiveLattice::emit(int s, int ci, int cj, int cell, int y, RowLayout& layout) const
{
    const int st = cells_[cell];
    if (st <= SPLIT_BASE)
    {
        const int base = SPLIT_BASE - st;
        const LevelGrid& F = grid(s - 1);
        const int childRow = std::min(y >> (s - 1), F.ny - 1);
        const int b = childRow - 2 * cj;   // 0 or 1
        for (int a = 0; a < 2; a++)
            if (2 * ci + a < F.nx)
                emit(s - 1, 2 * ci + a, childRow, base + 2 * b + a, y, layout);
        return;
    }
    CV_DbgAssert(st >= 0 || st == EXACT);
    const int n = layout.numSegments++;
    if (st == EXACT)
        layout.exactSeg.push_back(n);
    layout.segT[n] = st == EXACT ? nullptr : leaves_[st].T[0];
    layout.segK[2 * n] = st == EXACT ? 0.f : leaves_[st].K[0];
    layout.segK[2 * n + 1] = st == EXACT ? 0.f : leaves_[st].K[1];
    layout.segRow[n] = cj;
    layout.segStart[n] = ci << s;
    layout.segShift[n] = s;
}

void AdaptiveLattice::layoutRow(int y, int width, RowLayout& layout) const
{
    layout.band = y >> kFinestShift;
    layout.numSegments = 0;
    layout.exactSeg.clear();
    CV_DbgAssert(stripeRows(size_, top_, stripe_).start <= y && y < stripeRows(size_, top_, stripe_).end);
    for (int ci = 0; ci < grid(top_).nx; ci++)
        emit(top_, ci, stripe_, ci, y, layout);
    layout.segStart[layout.numSegments] = width;
}

void AdaptiveLattice::rowCoefficients(int y, RowLayout& layout) const
{
    for (int n = 0; n < layout.numSegments; n++)
    {
        const int s = layout.segShift[n];
        layout.segTy[n] = (double)(y - (layout.segRow[n] << s)) * kInvCell[s];
    }
    rowCoefficientsBatch(layout.segT.data(), layout.segTy.data(), layout.numSegments, layout.coef.data());
}

/** The ideal points of the pixels [x0, x1) of output row y into ux, uy (NaN where there is none). */
void idealPoints(const Matx33d& Pinv, int y, int x0, int x1, double* ux, double* uy)
{
    for (int x = x0; x < x1; x++)
    {
        Point2d u;
        if (!outputToIdeal(Pinv, x, y, u))
            u = Point2d(std::numeric_limits<double>::quiet_NaN(), 0.0);
        ux[x - x0] = u.x;
        uy[x - x0] = u.y;
    }
}

/** Exact source positions of n pixels whose ideal points are ux, uy (batched SIMD model
    evaluation) into xs, ys; dx, dy hold n doubles each. */
void exactSources(const BatchModel& bm, const double* ux, const double* uy, int n, double* dx, double* dy,
                  float* xs, float* ys)
{
    evalForwardBatch(bm, ux, uy, n, dx, dy, nullptr);
    for (int k = 0; k < n; k++)
    {
        const bool ok = !cvIsNaN(ux[k]);
        xs[k] = (float)(ok ? dx[k] : kNoSource);
        ys[k] = (float)(ok ? dy[k] : kNoSource);
    }
}

/** Exact source positions of the pixels [x0, x1) of output row y into xs, ys (from index 0); buf
    holds 4 (x1 - x0) doubles. */
void exactPixels(const BatchModel& bm, const Matx33d& Pinv, int y, int x0, int x1, double* buf, float* xs, float* ys)
{
    const int n = x1 - x0;
    idealPoints(Pinv, y, x0, x1, buf, buf + n);
    exactSources(bm, buf, buf + n, n, buf + 2 * n, buf + 3 * n, xs, ys);
}

/** Destination rows of one output row of the maps. */
struct MapRows
{
    int m1type;
    uchar* row1;
    uchar* row2;     //!< null for CV_32FC2
    size_t elem1;    //!< bytes per pixel in row1 and row2
    size_t elem2;
};

/** One output row from the lattice, written into the map rows; the cells that failed the check
    are evaluated exactly (exactBuf, exactXY: 4 doubles and 2 floats per pixel of the row). The
    layout is rebuilt only when the row enters a new band. */
void latticeRow(const AdaptiveLattice& lattice, const BatchModel& bm, const Geometry& geo, int y, int width,
                RowLayout& layout, double* exactBuf, float* exactXY, const MapRows& out, bool stream)
{
    if (layout.band != y >> kFinestShift)
        lattice.layoutRow(y, width, layout);
    lattice.rowCoefficients(y, layout);
    RowInterpJob job;
    job.width = width;
    job.numSegments = layout.numSegments;
    job.segStart = layout.segStart.data();
    job.segShift = layout.segShift.data();
    job.coef = layout.coef.data();
    job.offset = layout.segK.data();
    job.perspective = geo.idealBase;
    job.y = (float)y;
    const Matx33d& P = geo.Pinv;
    job.numX0 = P(0, 1) * y + P(0, 2);
    job.numXStep = P(0, 0);
    job.numY0 = P(1, 1) * y + P(1, 2);
    job.numYStep = P(1, 0);
    job.w0 = P(2, 1) * y + P(2, 2);
    job.wStep = P(2, 0);
    job.m1type = out.m1type;
    job.row1 = out.row1;
    job.row2 = out.row2;
    job.streamOut = stream && layout.exactSeg.empty();   // plain stores only, where some are rewritten
    interpolateMapRow(job);
    if (layout.exactSeg.empty())
        return;
    // The exact cells of the row in one batch: a cell alone would fill only one lane group.
    const int W = width;
    double* ux = exactBuf;
    double* uy = ux + W;
    int n = 0;
    for (int e : layout.exactSeg)
    {
        const int x0 = layout.segStart[e], x1 = layout.segStart[e + 1];
        idealPoints(P, y, x0, x1, ux + n, uy + n);
        n += x1 - x0;
    }
    exactSources(bm, ux, uy, n, uy + W, uy + 2 * W, exactXY, exactXY + W);
    n = 0;
    for (int e : layout.exactSeg)
    {
        const int x0 = layout.segStart[e], len = layout.segStart[e + 1] - x0;
        packMapRow(out.m1type, exactXY + n, exactXY + W + n, len, out.row1 + x0 * out.elem1,
                   out.row2 ? out.row2 + x0 * out.elem2 : nullptr, false);
        n += len;
    }
}

/** Per-thread buffers of the map rows: the exact pixels (4 doubles and 2 floats per pixel of a
    row) and the segments of the lattice rows. */
struct MapRowBuffers
{
    explicit MapRowBuffers(int width) : exactBuf(4 * (size_t)width), exactXY(2 * (size_t)width)
    {
        layout.reserve((size_t)latticeCells(width, kFinestShift));
    }
    std::vector<double> exactBuf;
    std::vector<float> exactXY;
    RowLayout layout;
};

/** Writes output rows of the maps, from a stripe's lattice or exactly. */
struct MapFill
{
    const BatchModel* bm;
    const Geometry* geo;
    int m1type;
    Mat* map1;
    Mat* map2;   //!< empty for CV_32FC2
    bool stream;

    /** Rows [rows.start, rows.end), interpolated from `lattice` (which covers them) or, when it is
        null, evaluated exactly. */
    void rows(const AdaptiveLattice* lattice, const Range& rows, MapRowBuffers& buf) const
    {
        const int W = map1->cols;
        buf.layout.band = -1;
        for (int y = rows.start; y < rows.end; y++)
        {
            const MapRows out = { m1type, map1->ptr(y), map2->empty() ? nullptr : map2->ptr(y), map1->elemSize(),
                                  map2->empty() ? 0 : map2->elemSize() };
            if (lattice)
            {
                latticeRow(*lattice, *bm, *geo, y, W, buf.layout, buf.exactBuf.data(), buf.exactXY.data(), out, stream);
            }
            else
            {
                exactPixels(*bm, geo->Pinv, y, 0, W, buf.exactBuf.data(), buf.exactXY.data(), buf.exactXY.data() + W);
                packMapRow(m1type, buf.exactXY.data(), buf.exactXY.data() + W, W, out.row1, out.row2, stream);
            }
        }
    }
};

/** The statistics of the whole map from those of its stripes. */
MapBuildInfo mergeStripes(const std::vector<MapBuildInfo>& stripes)
{
    MapBuildInfo all;
    all.lattice = true;
    for (const MapBuildInfo& s : stripes)
    {
        all.lattice = all.lattice && s.lattice;
        all.exactStripes += s.exactStripes;
        all.leaves += s.leaves;
        all.exactCells += s.exactCells;
        if (s.leaves > 0)
            all.finestCell = all.finestCell ? std::min(all.finestCell, s.finestCell) : s.finestCell;
        all.coarsestCell = std::max(all.coarsestCell, s.coarsestCell);
        all.evaluations += s.evaluations;
        all.worstSampledError = std::max(all.worstSampledError, s.worstSampledError);
    }
    return all;
}

/** Largest |Pinv q - q| over the image corners for an affine Pinv, px. */
double affineShift(const Matx33d& Pinv, Size size)
{
    double m = 0;
    for (int k = 0; k < 4; k++)
    {
        Point2d u;
        const double x = k & 1 ? size.width - 1.0 : 0.0, y = k & 2 ? size.height - 1.0 : 0.0;
        outputToIdeal(Pinv, x, y, u);
        m = std::max(m, cv::norm(u - Point2d(x, y)));
    }
    return m;
}

} // namespace

double mapTolerance(Size size)
{
    const int maxCoord = std::max(size.width, size.height) - 1;
    int e = 0;
    std::frexp((double)std::max(maxCoord, 1), &e);   // maxCoord in [2^(e-1), 2^e)
    return std::max(MAP_INTERP_TOL_PX, std::ldexp(1.0, e - 1 - 24));   // half an ulp of float there
}

void computeUndistortMaps(const DistortionModel& model, Size size, const Matx33d& Pinv, int m1type,
                          OutputArray _map1, OutputArray _map2, MapBuildInfo* info, double tolPx)
{
    CV_INSTRUMENT_REGION();
    CV_Assert(!model.empty());
    CV_Assert(size.width > 0 && size.height > 0);
    CV_Assert(m1type == CV_16SC2 || m1type == CV_32FC1 || m1type == CV_32FC2);
    CV_CheckGE(tolPx, 0.0, "interpolation tolerance must not be negative (0: automatic)");
    if (tolPx == 0)
        tolPx = mapTolerance(size);

    _map1.create(size, m1type);
    Mat map1 = _map1.getMat(), map2;
    if (m1type == CV_32FC2)
    {
        _map2.release();
    }
    else
    {
        _map2.create(size, m1type == CV_16SC2 ? CV_16UC1 : CV_32FC1);
        map2 = _map2.getMat();
    }

    const BatchModelStorage storage(model);
    const BatchModel& bm = storage.get();
    Geometry geo;
    geo.Pinv = Pinv;
    const bool affine = Pinv(2, 0) == 0 && Pinv(2, 1) == 0 && Pinv(2, 2) != 0;
    geo.idealBase = !affine || affineShift(Pinv, size) > kFloatBaseMaxShiftPx;
    int top = kCoarsestShift;
    while (top > kMinStripeShift && latticeCells(size.height, top) < kMinStripes)
        top--;
    while (top >= kFinestShift && !latticeAvoidsHorizon(Pinv, size, top))
        top--;   // the node boxes shrink with the step: the finer levels avoid the horizon too
    const bool useLattice = top >= kFinestShift;
    const int stripes = useLattice ? latticeCells(size.height, top) : 0;

    const size_t mapBytes = map1.total() * map1.elemSize() + (map2.empty() ? 0 : map2.total() * map2.elemSize());
    const MapFill fill = { &bm, &geo, m1type, &map1, &map2, mapBytes >= kStreamMinBytes };
    if (!useLattice)
    {
        parallel_for_(Range(0, size.height), [&](const Range& rows) {
            MapRowBuffers buf(size.width);
            fill.rows(nullptr, rows, buf);
        }, size.area() / 65536.0);
        if (info)
            *info = MapBuildInfo();
    }
    else
    {
        // Each task builds a run of consecutive stripes in one lattice, which reuses its memory
        // and the nodes each stripe shares with the one above.
        std::vector<MapBuildInfo> stripeInfo(stripes);
        parallel_for_(Range(0, stripes), [&](const Range& r) {
            MapRowBuffers buf(size.width);
            AdaptiveLattice lattice;
            for (int k = r.start; k < r.end; k++)
            {
                const Range rows = stripeRows(size, top, k);
                if (lattice.build(bm, model, geo, size, tolPx, top, k))
                {
                    stripeInfo[k] = lattice.info();
                    fill.rows(&lattice, rows, buf);
                }
                else
                {
                    stripeInfo[k].exactStripes = 1;
                    stripeInfo[k].evaluations = (size_t)size.width * rows.size();
                    fill.rows(nullptr, rows, buf);
                }
            }
        }, std::min(stripes, std::max(1, getNumThreads())));
        if (info)
            *info = mergeStripes(stripeInfo);
    }
    if (info)
        info->idealBase = geo.idealBase;
}

}}} // namespace cv::microdistort::detail
