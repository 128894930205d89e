#!/usr/bin/env python
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.
"""Python bindings of cv.microdistort.GenericDistortion on a synthetic planar target."""

import os
import shutil
import tempfile

import numpy as np
import cv2 as cv

from tests_common import NewOpenCVTests

IMAGE_SIZE = (1280, 1024)          # (w, h)
TRUE_COD = (700.0, 560.0)          # off the image centre (640, 512) by 77 px
NOISE_PX = 0.005                   # std-dev of the node detection noise


def make_target(misplacement=None):
    """25x21 nodes of a planar target seen through a homography and a radial distortion.

    misplacement: optional N x 2 displacement (target units) of the dots from their listed place.
    Returns (obj, img): N x 2 float64 target coordinates as listed (pitch 1) and distorted pixels.
    """
    gx, gy = np.meshgrid(np.arange(25, dtype=np.float64), np.arange(21, dtype=np.float64))
    obj = np.stack([gx.ravel(), gy.ravel()], axis=1)
    placed = obj if misplacement is None else obj + misplacement
    # Target -> ideal frame: 44 px per unit, 3 degrees of rotation, mild perspective, centred.
    a = np.deg2rad(3.0)
    s = 44.0
    H = np.array([[s * np.cos(a), -s * np.sin(a), 0.0],
                  [s * np.sin(a),  s * np.cos(a), 0.0],
                  [2e-4, -1e-4, 1.0]])
    centre = np.array([12.0, 10.0, 1.0])
    c = H.dot(centre)
    H[0, 2] = 640.0 - c[0] / c[2]
    H[1, 2] = 512.0 - c[1] / c[2]
    uh = np.hstack([placed, np.ones((len(obj), 1))]).dot(H.T)
    ideal = uh[:, :2] / uh[:, 2:]
    # Radial distortion about the COD, delta(rho) ~ rho^3 (odd, delta'(0) = 0): ~10 px in corners.
    v = ideal - np.array(TRUE_COD)
    rho2 = np.sum(v * v, axis=1, keepdims=True) / 1000.0 ** 2
    distorted = ideal + 0.02 * rho2 * v
    rng = np.random.RandomState(0x4d44)
    img = distorted + rng.normal(0.0, NOISE_PX, distorted.shape)
    return obj, img


def homography_rms(obj, pts):
    """RMS (px) of the best homography from the target to pts (what no distortion would leave)."""
    H, _ = cv.findHomography(obj, pts, 0)
    proj = cv.perspectiveTransform(obj.reshape(-1, 1, 2), H).reshape(-1, 2)
    return float(np.sqrt(np.mean(np.sum((proj - pts) ** 2, axis=1))))


_fitted = {}


def fitted_model():
    """One automatic fit shared by the tests (the model selection is the slow part)."""
    if not _fitted:
        obj, img = make_target()
        model = cv.microdistort.GenericDistortion_create()
        rms = model.fit([obj], [img], IMAGE_SIZE)
        _fitted.update(obj=obj, img=img, model=model, rms=rms)
    return _fitted


class microdistort_test(NewOpenCVTests):

    def setUp(self):
        super(microdistort_test, self).setUp()
        self.tmpdir = tempfile.mkdtemp(prefix="opencv_python_microdistort_")
        self.addCleanup(shutil.rmtree, self.tmpdir, True)

    def test_create_default(self):
        model = cv.microdistort.GenericDistortion_create()
        self.assertIsNotNone(model)
        self.assertTrue(model.empty())
        self.assertIsNotNone(cv.microdistort.GenericDistortion.create())

        p = model.getParams()
        self.assertEqual(p.radialKernel, cv.microdistort.RBF_CUBIC)
        self.assertEqual(p.asymmetricKernel, cv.microdistort.RBF_AUTOMATIC)
        self.assertEqual(p.numControlRadii, 0)
        self.assertEqual(tuple(p.controlLattice), (0, 0))
        self.assertEqual(p.polynomialDegree, -1)  # automatic
        self.assertLess(p.smoothing, 0)
        self.assertTrue(p.useAsymmetric)
        self.assertTrue(p.estimateCenter)
        self.assertEqual(p.numCentralNodes, 25)
        self.assertEqual(p.cvFolds, 0)  # GCV, or leave one view out from 3 views
        self.assertTrue(p.rejectOutliers)
        self.assertTrue(p.estimateTargetOffsets)
        self.assertEqual(p.criteria[1], 50)
        self.assertEqual(p.inverseCriteria[1], 20)

    def test_docstrings_read_as_plain_text(self):
        # The binding generator turns non-ASCII characters of the doxygen into HTML entities,
        # which help() prints as they are.
        module = cv.microdistort
        docs = []
        for name in dir(module):
            if name.startswith('_'):
                continue
            obj = getattr(module, name)
            docs.append((name, obj.__doc__))
            if isinstance(obj, type):
                docs += [(name + '.' + a, getattr(obj, a).__doc__) for a in dir(obj) if not a.startswith('_')]
        documented = [(n, d) for n, d in docs if d]
        self.assertGreater(len(documented), 30)
        for name, doc in documented:
            self.assertNotRegex(doc, r'&#?\w+;', name)
            self.assertTrue(all(ord(ch) < 128 for ch in doc), name)

    def test_create_custom_params(self):
        p = cv.microdistort.GenericDistortion.Params()
        p.radialKernel = cv.microdistort.RBF_QUINTIC
        p.numControlRadii = 6
        p.asymmetricKernel = cv.microdistort.RBF_GAUSSIAN
        p.controlLattice = (5, 4)
        p.smoothing = 1e-6
        p.useAsymmetric = False
        p.estimateCenter = False
        p.fixedCenter = TRUE_COD
        p.numCentralNodes = 30
        p.cvFolds = 3
        criteria = (cv.TERM_CRITERIA_COUNT + cv.TERM_CRITERIA_EPS, 40, 1e-11)
        p.criteria = criteria

        q = cv.microdistort.GenericDistortion_create(params=p).getParams()
        self.assertEqual(q.radialKernel, cv.microdistort.RBF_QUINTIC)
        self.assertEqual(q.numControlRadii, 6)
        self.assertEqual(q.asymmetricKernel, cv.microdistort.RBF_GAUSSIAN)
        self.assertEqual(tuple(q.controlLattice), (5, 4))
        self.assertEqual(q.smoothing, 1e-6)
        self.assertFalse(q.useAsymmetric)
        self.assertFalse(q.estimateCenter)
        self.assertEqual(tuple(q.fixedCenter), TRUE_COD)
        self.assertEqual(q.numCentralNodes, 30)
        self.assertEqual(q.cvFolds, 3)
        self.assertEqual(tuple(q.criteria), criteria)

    def test_fit_synthetic_grid(self):
        f = fitted_model()
        obj, img, model, rms = f['obj'], f['img'], f['model'], f['rms']
        # The data must need a distortion model at all: a homography alone leaves > 0.5 px.
        self.assertGreater(homography_rms(obj, img), 0.5)

        self.assertFalse(model.empty())
        self.assertEqual(model.getNumViews(), 1)
        self.assertEqual(tuple(model.getImageSize()), IMAGE_SIZE)
        self.assertAlmostEqual(rms, model.getRMS(), places=12)
        # Noise is 0.005 px; 0.05 px leaves room for the RBF approximation of rho^3.
        self.assertLess(rms, 0.05)
        self.assertEqual(model.getNodeResiduals(0).shape[0], len(obj))
        # The COD is off-centre by 77 px: an estimate stuck at the image centre fails this.
        cx, cy = model.getCenter()
        self.assertLess(np.hypot(cx - TRUE_COD[0], cy - TRUE_COD[1]), 15.0)
        # Independently of the model's own RMS: undistorted nodes are a homography of the target.
        und = model.undistortPoints(img)
        self.assertEqual(und.shape, img.shape)
        self.assertLess(homography_rms(obj, und), 0.05)

    def test_fit_custom_params(self):
        obj, img = make_target()
        p = cv.microdistort.GenericDistortion.Params()
        p.numControlRadii = 6
        p.useAsymmetric = False
        p.estimateCenter = False
        p.fixedCenter = TRUE_COD
        model = cv.microdistort.GenericDistortion_create(p)
        rms = model.fit([obj], [img], IMAGE_SIZE)
        self.assertLess(rms, 0.05)
        self.assertEqual(tuple(model.getCenter()), TRUE_COD)
        self.assertEqual(tuple(model.getCenterStdDev()), (0.0, 0.0))  # fixed, not refined
        self.assertEqual(model.getNumControlRadii(), 6)
        self.assertEqual(tuple(model.getControlLattice()), (0, 0))
        self.assertEqual(model.getPolynomialDegree(), 0)
        self.assertFalse(model.isCenterFallback())

    def test_lattice_kernel_is_reported_as_its_constant(self):
        automatic = fitted_model()['model'].getAsymmetricKernel()
        self.assertIn(automatic, (cv.microdistort.RBF_THIN_PLATE, cv.microdistort.RBF_QUINTIC))
        obj, img = make_target()
        p = cv.microdistort.GenericDistortion.Params()
        p.controlLattice = (4, 3)
        p.asymmetricKernel = cv.microdistort.RBF_QUINTIC
        model = cv.microdistort.GenericDistortion_create(p)
        model.fit([obj], [img], IMAGE_SIZE)
        self.assertEqual(tuple(model.getControlLattice()), (4, 3))
        self.assertEqual(model.getAsymmetricKernel(), cv.microdistort.RBF_QUINTIC)
        self.assertLess(homography_rms(obj, model.undistortPoints(img)), 0.05)

    def test_fit_polynomial_field(self):
        obj, img = make_target()
        p = cv.microdistort.GenericDistortion.Params()
        p.polynomialDegree = 5
        model = cv.microdistort.GenericDistortion_create(p)
        model.fit([obj], [img], IMAGE_SIZE)
        self.assertEqual(model.getParams().polynomialDegree, 5)
        self.assertEqual(model.getPolynomialDegree(), 5)
        self.assertEqual(tuple(model.getControlLattice()), (0, 0))
        self.assertLess(homography_rms(obj, model.undistortPoints(img)), 0.05)

    def test_fit_rejects_a_misdetected_node(self):
        obj, img = make_target()
        bad = img.copy()
        bad[100] += (2.0, -1.5)  # a detector's mismatch, 500 times the noise
        model = cv.microdistort.GenericDistortion_create()
        model.fit([obj], [bad], IMAGE_SIZE)
        self.assertTrue(model.isReliable())
        mask = model.getInlierMask(0)
        self.assertEqual(mask.shape[0], len(obj))
        self.assertEqual(mask[100], 0)
        self.assertEqual(int(mask.sum()), len(obj) - 1)
        self.assertIn('Outliers: 1 of %d nodes rejected' % len(obj), model.getFitReport())
        self.assertIn('Reliable: yes', model.getFitReport())
        # Undistorted, the nodes other than the bad one are a homography of the target.
        keep = np.arange(len(obj)) != 100
        self.assertLess(homography_rms(obj[keep], model.undistortPoints(bad)[keep]), 0.05)

    def test_fit_corrects_misplaced_target_rows(self):
        # Rows written 0.01 pitch (0.44 px) off their place in x, alternately left and right.
        gy = np.repeat(np.arange(21), 25)
        shift = np.zeros((len(gy), 2))
        shift[:, 0] = 0.01 * np.where(gy % 2 == 0, 1.0, -1.0)
        obj, img = make_target(shift)
        model = cv.microdistort.GenericDistortion_create()
        model.fit([obj], [img], IMAGE_SIZE)
        self.assertTrue(model.getParams().estimateTargetOffsets)
        self.assertTrue(model.isReliable(), model.getFitReport())
        moved = model.correctTargetPoints(obj)
        self.assertEqual(moved.shape, obj.shape)
        # The estimate follows the misplacement beyond its cubic trend over the rows (which one
        # view cannot tell from the lens's) to a few per cent, and explains the nodes down to
        # their noise.
        rows = np.arange(21, dtype=np.float64)
        row_shift = 0.01 * np.where(rows % 2 == 0, 1.0, -1.0)
        trend = np.polyval(np.polyfit(rows, row_shift, 3), rows)
        rough = shift.copy()
        rough[:, 0] -= trend[gy]
        self.assertLess(np.sqrt(np.mean((moved - obj - rough) ** 2)), 0.05 * np.sqrt(np.mean(rough ** 2)))
        self.assertLess(model.getRMS(), 0.05)
        p = cv.microdistort.GenericDistortion.Params()
        p.estimateTargetOffsets = False
        listed = cv.microdistort.GenericDistortion_create(p)
        listed.fit([obj], [img], IMAGE_SIZE)
        self.assertFalse(listed.isReliable())
        self.assertTrue(np.array_equal(listed.correctTargetPoints(obj), obj))

    def test_fit_bad_input(self):
        obj, img = make_target()
        model = cv.microdistort.GenericDistortion_create()
        with self.assertRaises(cv.error):
            model.fit([obj], [img[:-1]], IMAGE_SIZE)

    def test_fit_accepts_one_array_and_strided_views(self):
        # One view as a plain N x 2 array (the bindings pass it as its rows), and a strided slice
        # of a wider array: both are the same view as [obj], [img].
        obj, img = make_target()
        p = cv.microdistort.GenericDistortion.Params()
        p.numControlRadii = 6
        p.useAsymmetric = False
        rms = []
        wide = np.hstack([img, np.zeros_like(img)])
        for o, i in [([obj], [img]), (obj, img), (obj.astype(np.float32), img.astype(np.float32)),
                     ([obj], [wide[:, :2]])]:
            model = cv.microdistort.GenericDistortion_create(p)
            rms.append(model.fit(o, i, IMAGE_SIZE))
            self.assertEqual(model.getNumViews(), 1)
        self.assertEqual(rms[1], rms[0])
        self.assertEqual(rms[3], rms[0])
        self.assertAlmostEqual(rms[2], rms[0], delta=1e-4)   # float32 input rounds the nodes
        strided = model.undistortPoints(wide[:, :2])
        self.assertLess(cv.norm(strided, model.undistortPoints(img.copy()), cv.NORM_INF), 1e-12)

    def test_no_null_model_reaches_python(self):
        unfitted = cv.microdistort.GenericDistortion_create()
        fname = os.path.join(self.tmpdir, "unfitted.yml")
        with self.assertRaisesRegex(cv.error, "nothing to save"):
            unfitted.save(fname)
        model = fitted_model()['model']
        fname = os.path.join(self.tmpdir, "model.yml")
        model.save(fname)
        with self.assertRaisesRegex(cv.error, "has no node 'wrong-name'"):
            cv.microdistort.GenericDistortion_load(fname, 'wrong-name')
        with self.assertRaisesRegex(cv.error, "cannot open"):
            cv.microdistort.GenericDistortion_load(os.path.join(self.tmpdir, "missing.yml"))
        with self.assertRaisesRegex(cv.error, "cannot open .* for writing"):
            model.save(os.path.join(self.tmpdir, "no-such-folder", "model.yml"))

    def test_undistort_image_of_another_size(self):
        model = fitted_model()['model']
        w, h = IMAGE_SIZE
        half = np.full((h // 2, w // 2), 128, np.uint8)
        with self.assertRaisesRegex(cv.error, "IMAGE_SIZE_RESCALE"):
            model.undistortImage(half)
        out = model.undistortImage(half, sizePolicy=cv.microdistort.IMAGE_SIZE_RESCALE)
        self.assertEqual(out.shape, half.shape)

    def test_remap_bspline_at_exact_coordinates(self):
        # A ramp of 10 grey levels per px, sampled at 1/100 px steps: no 1/32 px rounding.
        ramp = np.tile(np.arange(40, dtype=np.float32) * 10, (8, 1))
        xs = (18 + 0.01 * np.arange(1, 100)).astype(np.float32)
        mapx = xs.reshape(1, -1)
        mapy = np.full_like(mapx, 4.0)
        out = cv.microdistort.remapBSpline(ramp, mapx, mapy)
        np.testing.assert_allclose(out.ravel(), 10 * xs, atol=2e-3)
        model = fitted_model()['model']
        w, h = IMAGE_SIZE
        image = np.random.RandomState(1).randint(0, 255, (h, w)).astype(np.uint8)
        corrected = model.undistortImage(image, interpolation=cv.microdistort.INTER_CUBIC_BSPLINE)
        self.assertEqual(corrected.shape, image.shape)

    def test_plane_projection(self):
        data = fitted_model()
        model = data['model']
        P = model.getPlaneProjection(0, 2.0)
        self.assertEqual(P.shape, (3, 3))
        # Target points through the view's homography and P: the target scaled by 2, translated.
        H = model.getHomography(0)
        S = P.dot(H)
        S = S / S[2, 2]
        np.testing.assert_allclose(S[:2, :2], 2.0 * np.eye(2), atol=1e-9)
        np.testing.assert_allclose(S[2, :2], [0.0, 0.0], atol=1e-12)

    def test_empty_points(self):
        model = fitted_model()['model']
        out = model.undistortPoints(np.zeros((0, 2), np.float64))
        self.assertTrue(out is None or out.size == 0)

    def test_points_round_trip(self):
        model = fitted_model()['model']
        gx, gy = np.meshgrid(np.linspace(200, 1080, 23), np.linspace(160, 864, 17))
        u = np.stack([gx.ravel(), gy.ravel()], axis=1)  # N x 2 CV_64F, inside the nodes' hull
        d = model.distortPoints(u)
        self.assertEqual(d.shape, u.shape)
        self.assertEqual(d.dtype, np.float64)
        self.assertGreater(cv.norm(d, u, cv.NORM_INF), 1.0)     # the model does distort
        u2 = model.undistortPoints(d)
        self.assertLess(cv.norm(u2, u, cv.NORM_INF), 1e-6)       # px; Newton stops at 1e-9 px

        n, u3, status = model.undistortPointsWithStatus(d)
        self.assertEqual(n, 0)
        self.assertTrue(np.all(status.ravel() == 1))
        self.assertLess(cv.norm(u3, u, cv.NORM_INF), 1e-6)

        # N x 1 CV_32FC2 in, same shape and depth out; float32 rounding at ~1000 px is ~6e-5 px.
        u32 = u.astype(np.float32).reshape(-1, 1, 2)
        d32 = model.distortPoints(u32)
        self.assertEqual(d32.shape, u32.shape)
        self.assertEqual(d32.dtype, np.float32)
        self.assertLess(cv.norm(d32.reshape(-1, 2).astype(np.float64), d, cv.NORM_INF), 1e-3)

    def test_undistort_rectify_map_types(self):
        model = fitted_model()['model']
        w, h = 643, 511                                           # odd: exercises the SIMD tails
        m32c2, m32c2_2 = model.initUndistortRectifyMap((w, h), cv.CV_32FC2)
        self.assertEqual(m32c2.shape, (h, w, 2))
        self.assertEqual(m32c2.dtype, np.float32)
        self.assertTrue(m32c2_2 is None or m32c2_2.size == 0)

        # Without newProjection the map holds D(q): compare with distortPoints at a few pixels.
        q = np.array([[0, 0], [w - 1, 0], [0, h - 1], [w - 1, h - 1], [321, 255], [17, 400]],
                     np.float64)
        dq = model.distortPoints(q)
        mq = m32c2[q[:, 1].astype(int), q[:, 0].astype(int)].astype(np.float64)
        self.assertLess(cv.norm(mq, dq, cv.NORM_INF), 2e-3)

        mx, my = model.initUndistortRectifyMap((w, h), cv.CV_32FC1)
        for m in (mx, my):
            self.assertEqual(m.shape, (h, w))
            self.assertEqual(m.dtype, np.float32)
        self.assertLess(cv.norm(mx, np.ascontiguousarray(m32c2[..., 0]), cv.NORM_INF), 1e-4)
        self.assertLess(cv.norm(my, np.ascontiguousarray(m32c2[..., 1]), cv.NORM_INF), 1e-4)

        for m1type in (cv.CV_16SC2, -1):                          # <= 0 means CV_16SC2
            xy, frac = model.initUndistortRectifyMap((w, h), m1type)
            self.assertEqual(xy.shape, (h, w, 2))
            self.assertEqual(xy.dtype, np.int16)
            self.assertEqual(frac.shape, (h, w))
            self.assertEqual(frac.dtype, np.uint16)
            # Fixed point with INTER_BITS = 5: integer part + (frac & 31) / 32, (frac >> 5) / 32.
            x = xy[..., 0] + (frac & 31) / 32.0
            y = xy[..., 1] + (frac >> 5) / 32.0
            self.assertLessEqual(np.max(np.abs(x - m32c2[..., 0])), 1.0 / 64 + 1e-3)
            self.assertLessEqual(np.max(np.abs(y - m32c2[..., 1])), 1.0 / 64 + 1e-3)

    def check_same_model(self, a, b):
        """Identical outputs of two models (a persistence round trip must be exact)."""
        self.assertEqual(tuple(b.getCenter()), tuple(a.getCenter()))
        self.assertEqual(b.getNumControlRadii(), a.getNumControlRadii())
        self.assertEqual(tuple(b.getControlLattice()), tuple(a.getControlLattice()))
        self.assertEqual(tuple(b.getImageSize()), tuple(a.getImageSize()))
        self.assertEqual(b.getSmoothing(), a.getSmoothing())
        img = fitted_model()['img']
        self.assertLessEqual(cv.norm(b.undistortPoints(img), a.undistortPoints(img), cv.NORM_INF),
                             1e-9)
        ma, _ = a.initUndistortRectifyMap((160, 120), cv.CV_32FC2)
        mb, _ = b.initUndistortRectifyMap((160, 120), cv.CV_32FC2)
        self.assertEqual(cv.norm(mb, ma, cv.NORM_INF), 0.0)

    def test_refine_dot_centers(self):
        # Dark dots drawn anti-aliased at sub-pixel centres, blurred, under a 30 % illumination ramp.
        h, w, r = 200, 300, 12.0
        truth = np.array([[60.3, 60.7], [150.6, 100.2], [240.2, 139.9]])
        img = np.full((h, w), 200, np.uint8)
        for x, y in truth:
            cv.circle(img, (int(round(x * 256)), int(round(y * 256))), int(round(r * 256)), 20, -1, cv.LINE_AA, 8)
        img = cv.GaussianBlur(img, (0, 0), 1.0)
        ramp = np.linspace(1.0, 0.7, w)[np.newaxis, :]
        img = np.clip(img * ramp, 0, 255).astype(np.uint8)
        start = (truth + [[0.8, -0.7]]).astype(np.float32).reshape(-1, 1, 2)
        n, refined, status = cv.microdistort.refineDotCenters(img, start, r, cv.microdistort.DOTS_DARK,
                                                              status=None)
        self.assertEqual(n, 3)
        self.assertEqual(status.ravel().tolist(), [1, 1, 1])
        # px: cv.circle's anti-aliasing, not the refinement, limits this
        self.assertLess(np.abs(refined.reshape(-1, 2) - truth).max(), 0.05)
        with self.assertRaises(cv.error):
            cv.microdistort.refineDotCenters(cv.merge([img, img, img]), start, r)


    def test_find_dot_grid(self):
        # A rotated dot lattice (pitch 30 px) that overfills a 640 x 480 view, one dot missing.
        h, w, pitch, a = 480, 640, 30.0, np.deg2rad(8.0)
        img = np.full((h, w), 210, np.uint8)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        drawn = {}
        for j in range(-15, 16):
            for i in range(-15, 16):
                if (i, j) == (3, 2):
                    continue
                x, y = R.dot([i * pitch, j * pitch]) + [w / 2.0, h / 2.0]
                if 0 <= x < w and 0 <= y < h:
                    cv.circle(img, (int(round(x * 16)), int(round(y * 16))), 7 * 16, 30, -1, cv.LINE_AA, 4)
                    drawn[(i, j)] = (x, y)
        img = cv.GaussianBlur(img, (0, 0), 1.0)
        n, points, indices, candidates, status = cv.microdistort.findDotGrid(img)
        self.assertEqual(points.shape[0], n)
        self.assertEqual(indices.shape[0], n)
        self.assertGreater(n, 250)
        self.assertEqual(candidates.shape[0], status.shape[0])
        self.assertEqual(int(np.sum(status == cv.microdistort.DOT_INDEXED)), n)
        # Indices are lattice coordinates up to the grid's origin (and a quarter turn): differences
        # between indexed dots are those of their true lattice positions.
        pts = points.reshape(-1, 2)
        idx = indices.reshape(-1, 2)
        truth_pts = np.array(list(drawn.values()))
        truth_idx = np.array(list(drawn.keys()))
        nearest = [int(np.argmin(np.sum((truth_pts - p) ** 2, axis=1))) for p in pts]
        self.assertLess(max(np.hypot(*(truth_pts[k] - p)) for k, p in zip(nearest, pts)), 0.2)
        d_found = idx - idx[0]
        d_true = truth_idx[nearest] - truth_idx[nearest[0]]
        self.assertTrue(np.array_equal(d_found, d_true) or np.array_equal(d_found[:, ::-1] * [1, -1], d_true)
                        or np.array_equal(d_found[:, ::-1] * [-1, 1], d_true))

    def test_find_chessboard_grid(self):
        # A chessboard of 40 px squares, rotated by 5 degrees, whose right part the view cuts off.
        h, w, sq, a = 480, 640, 40.0, np.deg2rad(5.0)
        ys, xs = np.mgrid[0:h, 0:w].astype(np.float64)
        u = (np.cos(a) * (xs - 100) + np.sin(a) * (ys - 80)) / sq
        v = (-np.sin(a) * (xs - 100) + np.cos(a) * (ys - 80)) / sq
        board = (u >= 0) & (v >= 0) & (u < 16) & (v < 9)
        img = np.where(board & ((np.floor(u) + np.floor(v)) % 2 == 0), 30, 220).astype(np.uint8)
        img = cv.GaussianBlur(img, (0, 0), 1.0)
        n, points, indices = cv.microdistort.findChessboardGrid(img, (5, 4))
        self.assertGreater(n, 40)
        pts = points.reshape(-1, 2)
        idx = indices.reshape(-1, 2).astype(np.float64)
        # Every corner is where its board coordinates put it, up to one similarity of the lattice.
        A, _ = cv.estimateAffine2D(idx, pts)
        pred = idx.dot(A[:, :2].T) + A[:, 2]
        self.assertLess(np.max(np.hypot(*(pred - pts).T)), 0.5)
        self.assertAlmostEqual(np.sqrt(abs(np.linalg.det(A[:, :2]))), sq, delta=0.5)
        blank = np.full((h, w), 128, np.uint8)
        self.assertEqual(cv.microdistort.findChessboardGrid(blank, (5, 4))[0], 0)

    def test_save_load_yml(self):
        model = fitted_model()['model']
        fname = os.path.join(self.tmpdir, "model.yml")
        model.save(fname)
        loaded = cv.microdistort.GenericDistortion_load(fname)
        self.assertIsNotNone(loaded)
        self.assertFalse(loaded.empty())
        self.check_same_model(model, loaded)

    def test_write_read_json(self):
        model = fitted_model()['model']
        fname = os.path.join(self.tmpdir, "model.json")
        fs = cv.FileStorage(fname, cv.FILE_STORAGE_WRITE)
        model.write(fs, "md_model")
        fs.release()

        fs = cv.FileStorage(fname, cv.FILE_STORAGE_READ)
        restored = cv.microdistort.GenericDistortion_create()
        restored.read(fs.getNode("md_model"))
        fs.release()
        self.check_same_model(model, restored)
        self.check_same_model(model, cv.microdistort.GenericDistortion.load(fname, "md_model"))

    def test_points_file_round_trip(self):
        obj, img = make_target()
        fname = os.path.join(self.tmpdir, "points.json")
        cv.microdistort.writeCalibrationPoints(fname, [obj, obj[:100]], [img, img[:100]], IMAGE_SIZE)
        size, obj2, img2 = cv.microdistort.readCalibrationPoints(fname)
        self.assertEqual(tuple(size), IMAGE_SIZE)
        self.assertEqual(len(obj2), 2)
        self.assertTrue(np.array_equal(obj2[0], obj))
        self.assertTrue(np.array_equal(img2[1], img[:100]))

    def test_radial_profile(self):
        model = fitted_model()['model']
        rho = np.linspace(0.0, 900.0, 10)
        delta = model.computeRadialProfile(rho).ravel()
        self.assertEqual(delta.shape, rho.shape)
        self.assertEqual(delta[0], 0.0)
        # The target's barrel-free rho^3 field moves nodes outwards: the profile grows with rho.
        self.assertTrue(np.all(np.diff(delta[3:]) > 0))

    def test_calibrate_sample_on_a_rendered_dot_grid(self):
        # A dot grid (pitch 30 px) that overfills a 1000 x 800 view, seen through 2 % barrel about
        # an off-centre point; the sample detects, fits, writes the model and corrects the image.
        w, h, pitch, cod, k = 1000, 800, 30.0, np.array([530.0, 380.0]), -0.02
        ideal = np.full((h, w), 220, np.uint8)
        for y in np.arange(-pitch, h + pitch, pitch) + 7.3:
            for x in np.arange(-pitch, w + pitch, pitch) + 11.1:
                cv.circle(ideal, (int(round(x * 16)), int(round(y * 16))), 8 * 16, 40, -1, cv.LINE_AA, 4)
        ideal = cv.GaussianBlur(ideal, (0, 0), 0.8)

        def to_ideal(d):
            """distorted -> ideal pixels: 2 % barrel at the farthest corner."""
            v = (d - cod) / 640.0
            return cod + (d - cod) * (1 + k * np.sum(v * v, axis=-1, keepdims=True))

        xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        m = to_ideal(np.stack([xs, ys], -1)).astype(np.float32)
        image = cv.remap(ideal, m[..., 0], m[..., 1], cv.INTER_CUBIC)
        fname = os.path.join(self.tmpdir, "grid.png")
        cv.imwrite(fname, image)

        import importlib.util
        here = os.path.dirname(os.path.abspath(__file__))
        spec = importlib.util.spec_from_file_location(
            "calibrate_sample", os.path.join(here, "..", "..", "..", "samples", "calibrate.py"))
        sample = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(sample)
        out = os.path.join(self.tmpdir, "out")
        self.assertEqual(sample.main([fname, "--out", out]), 0)

        model = cv.microdistort.GenericDistortion_load(os.path.join(out, "model.yml"))
        self.assertTrue(model.isReliable())
        self.assertTrue(os.path.exists(os.path.join(out, "residuals.png")))
        corrected = cv.imread(os.path.join(out, "corrected_grid.png"), cv.IMREAD_UNCHANGED)
        self.assertEqual(corrected.shape, image.shape)
        # The correction against the truth, after the best homography, inside the image.
        grid = np.stack(np.meshgrid(np.linspace(100, 900, 9), np.linspace(100, 700, 7)), -1).reshape(-1, 2)
        ours = model.undistortPoints(grid).reshape(-1, 2)
        err = homography_rms(ours, to_ideal(grid))
        uncorrected = homography_rms(grid, to_ideal(grid))
        print("rendered dot grid: correction error %.4f px, uncorrected %.4f px" % (err, uncorrected))
        self.assertGreater(uncorrected, 0.5)   # the barrel is real
        self.assertLess(err, uncorrected / 20)


if __name__ == '__main__':
    NewOpenCVTests.bootstrap()
