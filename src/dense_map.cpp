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

/** Exact G = D(u(q)) - base(q) at the nodes q = (i h, j h), i = -1..nx+1, j = -1..ny+1, of one
    level (h = 2^shift; nx, ny cells cover the image; the outer ring gives every cell a centred
    4 x 4 stencil). Nodes are evaluated on demand and stored in blocks of 16 x 16 nodes allocated
    when first touched, so that fine levels used around a few points stay small. A node holds NaN
    until requested, +inf while queued for evaluation. */
struct LevelGrid
{
    enum { BLOCK_SHIFT = 4, BLOCK = 1 << BLOCK_SHIFT };
    int nx = 0, ny = 0;

    bool ready() const { return !blocks_.empty(); }
    void init(Size size, int s)
    {
        nx = latticeCells(size.width, s);
        ny = latticeCells(size.height, s);
        blockCols_ = (nx + 3 + BLOCK - 1) >> BLOCK_SHIFT;
        blocks_.assign((size_t)blockCols_ * ((ny + 3 + BLOCK - 1) >> BLOCK_SHIFT), std::vector<double>());
    }
    /** The node, allocating its block (not thread-safe). */
    double* node(int i, int j)
    {
        std::vector<double>& b = blocks_[blockIndex(i, j)];
        if (b.empty())
            b.assign(2 * BLOCK * BLOCK, std::numeric_limits<double>::quiet_NaN());
        return &b[offset(i, j)];
    }
    /** The node if its block exists, else null. */
    const double* find(int i, int j) const
    {
        const std::vector<double>& b = blocks_[blockIndex(i, j)];
        return b.empty() ? nullptr : &b[offset(i, j)];
    }
    bool has(int i, int j) const
    {
        const double* g = find(i, j);
        return g && std::isfinite(g[0]);
    }

private:
    size_t blockIndex(int i, int j) const { return (size_t)((j + 1) >> BLOCK_SHIFT) * blockCols_ + ((i + 1) >> BLOCK_SHIFT); }
    static size_t offset(int i, int j) { return 2 * ((size_t)((j + 1) & (BLOCK - 1)) * BLOCK + ((i + 1) & (BLOCK - 1))); }

    int blockCols_ = 0;
    std::vector<std::vector<double> > blocks_;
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
    them, and touch fresh memory, once per doubling). */
class LeafStore
{
public:
    enum { CHUNK_SHIFT = 8, CHUNK = 1 << CHUNK_SHIFT };
    size_t size() const { return size_; }
    /** Appends one leaf, to be filled through operator[] (not thread-safe; filling is). */
    void grow()
    {
        if ((size_ & (CHUNK - 1)) == 0)
            chunks_.emplace_back(new Leaf[CHUNK]);   // default-initialised: every leaf is written before it is read
        size_++;
    }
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

/** Quadtree of lattice cells from 2^kCoarsestShift px down to 2^kFinestShift px. A cell whose
    interpolation error, checked against exact evaluation at its centre and its four edge
    midpoints (nodes of the level below) and at the kernel centres inside it, fits the budget is a
    leaf; otherwise it is split into its four children; a cell of the finest size that still fails
    is evaluated exactly. For a smooth field the leading error term of the tensor-product cubic is a
    sum of two 1-D terms (t + 1) t (t - 1) (t - 2) f^(4) / 24, whose extremes over the cell are at
    exactly the regular check points; within a few cells of a thin-plate centre higher terms
    matter and the error between the samples was measured up to 1.5 times the sampled one, which
    MAP_SAMPLE_SAFETY covers. Adjacent leaves of different sizes may differ on their common edge by
    up to twice the bound. Memory: the node blocks touched, one Leaf per leaf and 4 ints per split
    cell; requests are evaluated in batches of at most kMaxQueue nodes. */
class AdaptiveLattice
{
public:
    /** Builds the tree; false when exact per-pixel evaluation is needed or cheaper. */
    bool build(const BatchModel& bm, const DistortionModel& model, const Geometry& geo, Size size, double tolPx);

    /** The segments of output row y (the same for every row of its band y >> kFinestShift). */
    void layoutRow(int y, int width, RowLayout& layout) const;

    /** The 8 row-polynomial coefficients of every segment of the layout at row y (zero for the
        segments evaluated exactly). */
    void rowCoefficients(int y, RowLayout& layout) const;

    /** Whether some cells are evaluated exactly. */
    bool hasExactCells() const { return info_.exactCells > 0; }

    /** Statistics of the built tree. */
    MapBuildInfo info() const { return info_; }

    /** Upper bound of the segments of a row. */
    size_t maxSegments() const { return (size_t)latticeCells(size_.width, kFinestShift); }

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
    LevelGrid& grid(int s) { return grids_[s - (kFinestShift - 1)]; }
    const LevelGrid& grid(int s) const { return grids_[s - (kFinestShift - 1)]; }
    /** Queues a node for evaluateRequested() unless known or queued. */
    void request(int s, int i, int j)
    {
        LevelGrid& L = grid(s);
        if (!L.ready())
            L.init(size_, s);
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
    void cellPoly(int s, int ci, int cj, CellPoly& p) const;
    double checkError(int s, int ci, int cj) const;
    void addSingularSamples(const BatchModel& bm, const DistortionModel& model, Size size);
    double threshold(double coefSum) const;
    void emit(int s, int ci, int cj, int cell, int y, RowLayout& layout) const;

    const BatchModel* bm_ = nullptr;
    const Geometry* geo_ = nullptr;
    Size size_;
    int top_ = kCoarsestShift;
    std::vector<LevelGrid> grids_;     //!< levels kFinestShift - 1 .. top_
    std::vector<int> cells_;           //!< the top level's cells (row-major), then the children of split cells
    LeafStore leaves_;
    double tol_ = MAP_INTERP_TOL_PX;
    MapBuildInfo info_;
    size_t evaluations_ = 0;
    std::vector<Point2d> singularQ_;   //!< output pixels where the kernels are not smooth (clamped to the image)
    std::vector<Vec2d> singularG_;     //!< exact G there
    std::vector<Point3i> queue_;       //!< requested nodes (i, j, level)
};

/** Evaluates every requested node not known yet; a node at the position of a known node of a
    coarser level (both indices even) is copied. */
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
        tasks.push_back(Task{ q.z, q.x, q.y, g });
    }
    queue_.clear();
    const int chunk = 128;
    const int numChunks = (int)((tasks.size() + chunk - 1) / chunk);
    parallel_for_(Range(0, numChunks), [&](const Range& r) {
        double ux[chunk], uy[chunk], bx[chunk], by[chunk], dx[chunk], dy[chunk];
        for (int c = r.start; c < r.end; c++)
        {
            const int t0 = c * chunk, n = std::min((int)tasks.size() - t0, chunk);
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
    });
    evaluations_ += tasks.size();
}

/** The bicubic of cell (ci, cj) of level s from its 4 x 4 node stencil. */
void AdaptiveLattice::cellPoly(int s, int ci, int cj, CellPoly& p) const
{
    const LevelGrid& L = grid(s);
    double G[4][4][2];   // G[b][a]: stencil node (ci - 1 + a, cj - 1 + b)
    for (int b = 0; b < 4; b++)
        for (int a = 0; a < 4; a++)
        {
            const double* g = L.find(ci - 1 + a, cj - 1 + b);
            G[b][a][0] = g[0];
            G[b][a][1] = g[1];
        }
    p.coefSum = 0;
    for (int c = 0; c < 2; c++)
    {
        double H[4][4];   // H[b][k]: coefficient of tx^k along stencil row b
        for (int b = 0; b < 4; b++)
            for (int k = 0; k < 4; k++)
                H[b][k] = kPow[k][0] * G[b][0][c] + kPow[k][1] * G[b][1][c] + kPow[k][2] * G[b][2][c] +
                          kPow[k][3] * G[b][3][c];
        for (int k = 0; k < 4; k++)
            for (int l = 0; l < 4; l++)
                p.A[c][k][l] = kPow[l][0] * H[0][k] + kPow[l][1] * H[1][k] + kPow[l][2] * H[2][k] + kPow[l][3] * H[3][k];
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
    const LevelGrid& L = grid(s), &F = grid(s - 1);
    const double w[4] = { -1.0 / 16, 9.0 / 16, 9.0 / 16, -1.0 / 16 };
    double row[4][2] = {}, col[2][2] = {};   // halfway along stencil rows b; down stencil columns 1, 2
    for (int b = 0; b < 4; b++)
        for (int a = 0; a < 4; a++)
        {
            const double* g = L.find(ci - 1 + a, cj - 1 + b);
            for (int c = 0; c < 2; c++)
            {
                row[b][c] += w[a] * g[c];
                if (a == 1 || a == 2)
                    col[a - 1][c] += w[b] * g[c];
            }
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

void AdaptiveLattice::requestLevel(int s, const std::vector<Active>& active)
{
    if (!grid(s).ready())
        grid(s).init(size_, s);
    for (const Active& c : active)
    {
        for (int b = -1; b <= 2; b++)
            for (int a = -1; a <= 2; a++)
                request(s, c.ci + a, c.cj + b);
        for (int b = 0; b <= 2; b++)
            for (int a = 0; a <= 2; a++)
                if ((a & 1) || (b & 1))   // the centre and the edge midpoints
                    request(s - 1, 2 * c.ci + a, 2 * c.cj + b);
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
    // The cells are independent: checked at the samples in parallel; a slot is appended (serially)
    // for each cell they do not reject, whose bicubic is then formed once, in parallel, and kept if
    // it also fits with its own rounding budget. A slot whose cell fails that (rare: the budget
    // counts only the fractional part of the constant term) stays unused.
    std::vector<uchar> maybe(active.size(), 0);
    parallel_for_(Range(0, (int)active.size()), [&](const Range& r) {
        for (int a = r.start; a < r.end; a++)
        {
            const Active& c = active[a];
            err[a] = std::max(err[a], checkError(s, c.ci, c.cj));
            maybe[a] = err[a] <= threshold(0);
        }
    }, active.size() / 512.0);
    const size_t firstLeaf = leaves_.size();
    for (size_t a = 0; a < active.size(); a++)
        if (maybe[a])
        {
            leafIndex[a] = (int)leaves_.size();
            leaves_.grow();
        }
    parallel_for_(Range(0, (int)active.size()), [&](const Range& r) {
        for (int a = r.start; a < r.end; a++)
        {
            if (leafIndex[a] < 0)
                continue;
            CellPoly p;
            cellPoly(s, active[a].ci, active[a].cj, p);
            if (!(err[a] <= threshold(p.coefSum)))
            {
                leafIndex[a] = -1;
                continue;
            }
            Leaf& leaf = leaves_[(size_t)leafIndex[a]];
            for (int m = 0; m < 2; m++)
            {
                leaf.K[m] = (float)p.K[m];
                for (int k = 0; k < 4; k++)
                    for (int l = 0; l < 4; l++)
                        leaf.T[l][4 * m + k] = (float)p.A[m][k][l];
            }
        }
    }, (leaves_.size() - firstLeaf) / 512.0);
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
                            double tolPx)
{
    tol_ = tolPx;
    bm_ = &bm;
    geo_ = &geo;
    size_ = size;
    top_ = kCoarsestShift;
    while (top_ >= kFinestShift && !latticeAvoidsHorizon(geo.Pinv, size, top_))
        top_--;   // the node boxes shrink with the step: the finer levels avoid the horizon too
    if (top_ < kFinestShift)
        return false;
    grids_.assign(top_ - kFinestShift + 2, LevelGrid());

    addSingularSamples(bm, model, size);
    const size_t pixels = (size_t)size.area();
    evaluations_ = singularQ_.size();
    grid(top_).init(size, top_);
    std::vector<Active> active, next;
    cells_.assign((size_t)grid(top_).nx * grid(top_).ny, (int)NOT_A_CELL);
    for (int cj = 0; cj < grid(top_).ny; cj++)
        for (int ci = 0; ci < grid(top_).nx; ci++)
            active.push_back(Active{ ci, cj, cj * grid(top_).nx + ci });
    // Per singular sample, the index in `active` of the cell holding it (-1: none, or a leaf above).
    std::vector<int> sampleCell(singularQ_.size());
    for (size_t k = 0; k < singularQ_.size(); k++)
    {
        const double h = 1 << top_;
        const int ci = std::min((int)(singularQ_[k].x / h), grid(top_).nx - 1);
        const int cj = std::min((int)(singularQ_[k].y / h), grid(top_).ny - 1);
        sampleCell[k] = cj * grid(top_).nx + ci;
    }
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
    info_.evaluations = evaluations_ + ((size_t)info_.exactCells << (2 * kFinestShift));
    return info_.evaluations < pixels;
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
    const int cj = std::min(y >> top_, grid(top_).ny - 1);
    for (int ci = 0; ci < grid(top_).nx; ci++)
        emit(top_, ci, cj, cj * grid(top_).nx + ci, y, layout);
    layout.segStart[layout.numSegments] = width;
}

void AdaptiveLattice::rowCoefficients(int y, RowLayout& layout) const
{
    for (int n = 0; n < layout.numSegments; n++)
    {
        const int s = layout.segShift[n];
        layout.segTy[n] = (double)(y - (layout.segRow[n] << s)) / (1 << s);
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
    AdaptiveLattice lattice;
    const bool useLattice = lattice.build(bm, model, geo, size, tolPx);
    if (info)
    {
        *info = useLattice ? lattice.info() : MapBuildInfo();
        info->idealBase = geo.idealBase;
    }

    const size_t mapBytes = map1.total() * map1.elemSize() + (map2.empty() ? 0 : map2.total() * map2.elemSize());
    const bool stream = mapBytes >= kStreamMinBytes;
    parallel_for_(Range(0, size.height), [&](const Range& rows) {
        const int W = size.width;
        // Exact pixels: whole rows without the lattice, the exact cells of a row with it.
        const int exactWidth = !useLattice || lattice.hasExactCells() ? W : 0;
        std::vector<double> exactBuf(4 * (size_t)exactWidth);
        std::vector<float> exactXY(2 * (size_t)exactWidth);
        RowLayout layout;
        if (useLattice)
            layout.reserve(lattice.maxSegments());
        for (int y = rows.start; y < rows.end; y++)
        {
            const MapRows out = { m1type, map1.ptr(y), map2.empty() ? nullptr : map2.ptr(y), map1.elemSize(),
                                  map2.empty() ? 0 : map2.elemSize() };
            if (useLattice)
            {
                latticeRow(lattice, bm, geo, y, W, layout, exactBuf.data(), exactXY.data(), out, stream);
            }
            else
            {
                exactPixels(bm, Pinv, y, 0, W, exactBuf.data(), exactXY.data(), exactXY.data() + W);
                packMapRow(m1type, exactXY.data(), exactXY.data() + W, W, out.row1, out.row2, stream);
            }
        }
    }, size.area() / 65536.0);
}

}}} // namespace cv::microdistort::detail
