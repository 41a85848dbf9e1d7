"""DRRs from Python, ray cast and from a light slab, bit for bit against the lfdrr tool's."""
import gc
import os
import tempfile
import unittest
import warnings

import numpy as np

import lightfielddrr as lf
import lfdrr_fixtures as fx


class DRRTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ct = lf.read_ct(fx.path("ct.mha"))
        cls.geometry = lf.Geometry.read(fx.path("geometry.json"))

    def assertSameBits(self, python, cli):
        self.assertEqual(python.dtype, np.float32)
        self.assertEqual(python.shape, (fx.DETECTOR[1], fx.DETECTOR[0]))
        self.assertEqual(python.shape, cli.shape)
        # A DRR of the phantom, not an empty image that would match trivially.
        self.assertGreater(float(np.abs(python).max()), 1.0)
        self.assertGreater(len(np.unique(python)), 100)
        self.assertEqual(python.tobytes(), cli.tobytes())

    def test_ray_cast_equals_the_tool(self):
        drr = lf.drr(self.ct, self.geometry, fx.POSE, threads=fx.THREADS)
        self.assertSameBits(drr, fx.read_mha(fx.path("drr_rc.mha")))

    def test_ray_cast_is_the_same_on_any_thread_count(self):
        cli = fx.read_mha(fx.path("drr_rc.mha"))
        self.assertSameBits(lf.drr(self.ct, self.geometry, fx.POSE, serial=True), cli)
        self.assertSameBits(lf.drr(self.ct, self.geometry, fx.POSE, threads=1), cli)
        self.assertSameBits(lf.drr(self.ct, self.geometry, list(fx.POSE)), cli)

    def test_raw_values_equal_the_tool(self):
        drr = lf.drr(self.ct, self.geometry, np.array(fx.POSE), raw=True, serial=True)
        self.assertSameBits(drr, fx.read_mha(fx.path("drr_raw.mha")))
        self.assertFalse(np.array_equal(drr, lf.drr(self.ct, self.geometry, fx.POSE)))

    def test_ct_from_numpy_equals_the_tool(self):
        voxels = self.ct.array.copy()
        ct = lf.CT(voxels, spacing=self.ct.spacing, origin=self.ct.origin, direction=self.ct.direction.tolist())
        self.assertSameBits(lf.drr(ct, self.geometry, fx.POSE, threads=fx.THREADS),
                            fx.read_mha(fx.path("drr_rc.mha")))

    def test_light_field_equals_the_tool(self):
        slab = lf.Slab.read(fx.path("slab.nrrd"), self.geometry)
        drr = lf.drr(slab, self.geometry, fx.POSE, threads=fx.THREADS)
        cli = fx.read_mha(fx.path("drr_lf.mha"))
        self.assertSameBits(drr, cli)
        self.assertSameBits(lf.drr(slab, self.geometry, fx.POSE, serial=True), cli)
        # It approximates the exact DRR, and differs from it.
        exact = fx.read_mha(fx.path("drr_rc.mha"))
        self.assertFalse(np.array_equal(drr, exact))
        self.assertLess(float(np.abs(drr - exact).mean()), 0.05 * float(exact.mean()))

    def test_light_field_from_a_computed_slab_equals_the_tool(self):
        slab = lf.compute_slab(self.ct, self.geometry, focal_size=fx.FOCAL_SIZE, image_size=fx.IMAGE_SIZE,
                               threads=fx.THREADS)
        self.assertSameBits(lf.drr(slab, self.geometry, fx.POSE), fx.read_mha(fx.path("drr_lf.mha")))

    def test_batches_equal_one_pose_at_a_time(self):
        slab = lf.Slab.read(fx.path("slab.nrrd"), self.geometry)
        poses = np.array([fx.POSE, (0, 0, 0, 0, 0, 0), (-1.0, 2.0, 0.5, 1.5, -0.5, 2.0)])
        stack = lf.drr(slab, self.geometry, poses=poses, threads=2)
        self.assertEqual(stack.shape, (3, fx.DETECTOR[1], fx.DETECTOR[0]))
        for k, pose in enumerate(poses):
            self.assertSameBits(stack[k], lf.drr(slab, self.geometry, tuple(pose), threads=2))
        self.assertEqual(lf.drr(slab, self.geometry, poses=poses, threads=1).tobytes(), stack.tobytes())
        rays = lf.drr(self.ct, self.geometry, poses=poses[:2])
        self.assertEqual(rays.shape, (2, fx.DETECTOR[1], fx.DETECTOR[0]))
        self.assertSameBits(rays[0], lf.drr(self.ct, self.geometry, fx.POSE))
        for kwargs, message in [(dict(poses=np.zeros((3, 5))), "poses: expected an (N, 6) array"),
                                (dict(poses=np.zeros((0, 6))), "poses: expected an (N, 6) array"),
                                (dict(poses=np.array([[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 40.0]])), "pose 2:"),
                                (dict(poses=poses, pose=fx.POSE), "not both")]:
            with self.assertRaises(lf.Error) as raised:
                lf.drr(slab, self.geometry, **kwargs)
            self.assertIn(message, str(raised.exception))

    def test_several_views_equal_each_view_alone(self):
        lateral = lf.Geometry.from_conventional(gantry=90, isocenter=self.ct, detector=(24, 20), spacing=(8, 8))
        views = lf.drr(self.ct, [self.geometry, lateral], fx.POSE, threads=2)
        self.assertEqual(len(views), 2)
        self.assertSameBits(views[0], lf.drr(self.ct, self.geometry, fx.POSE))
        alone = lf.drr(self.ct, lateral, fx.POSE)
        self.assertEqual(views[1].shape, (20, 24))
        self.assertGreater(float(np.abs(alone).max()), 1.0)
        self.assertEqual(views[1].tobytes(), alone.tobytes())
        poses = np.array([fx.POSE, (0, 0, 0, 0, 0, 0)])
        stacks = lf.drr(self.ct, [self.geometry, lateral], poses=poses)
        self.assertEqual(stacks[1].shape, (2, 20, 24))
        self.assertEqual(stacks[1][0].tobytes(), views[1].tobytes())
        self.assertSameBits(stacks[0][1], lf.drr(self.ct, self.geometry))
        slab = lf.Slab.read(fx.path("slab.nrrd"), self.geometry)
        self.assertSameBits(lf.drr([slab], [self.geometry], fx.POSE)[0], lf.drr(slab, self.geometry, fx.POSE))
        elsewhere = lf.Geometry.from_conventional(gantry=90, isocenter=(0.0, 7.0, 0.0), detector=(24, 20),
                                                  spacing=(8, 8))
        for call, message in [(lambda: lf.drr(self.ct, [self.geometry, self.geometry]), "same geometry"),
                              (lambda: lf.drr(self.ct, [self.geometry, elsewhere]), "isocenters of views 1 and 2"),
                              (lambda: lf.drr(self.ct, []), "at least one geometry"),
                              (lambda: lf.drr([slab], [self.geometry, lateral]), "slab: 1 slabs for 2")]:
            with self.assertRaises(lf.Error) as raised:
                call()
            self.assertIn(message, str(raised.exception))

    def test_files_written_by_python_drive_the_tool(self):
        # A lateral view on a non-square detector with non-square pixels: rows and columns cannot be confused.
        g = lf.Geometry.from_conventional(gantry=90, isocenter=self.ct, detector=(48, 40), spacing=(4, 5))
        with tempfile.TemporaryDirectory() as folder:
            name = lambda n: os.path.join(folder, n)
            g.write(name("lateral.json"))
            pose = fx.pose_text(fx.POSE)
            fx.lfdrr("drr", "--ct", fx.path("ct.mha"), "--geometry", name("lateral.json"), "--pose", pose, "-o",
                     name("rc.mha"))
            drr = lf.drr(self.ct, g, fx.POSE)
            self.assertEqual(drr.shape, (40, 48))
            self.assertEqual(drr.tobytes(), fx.read_mha(name("rc.mha")).tobytes())
            slab = lf.compute_slab(self.ct, g, focal_size=(6, 5), image_size=(40, 32))
            slab.write(name("slab.nrrd"))
            fx.lfdrr("drr", "--slab", name("slab.nrrd"), "--geometry", name("lateral.json"), "--pose", pose, "-o",
                     name("lf.mha"))
            drr = lf.drr(slab, g, fx.POSE)
            self.assertEqual(drr.shape, (40, 48))
            self.assertGreater(float(drr.max()), 1.0)
            self.assertEqual(drr.tobytes(), fx.read_mha(name("lf.mha")).tobytes())

    def test_the_array_owns_its_image(self):
        drr = lf.drr(self.ct, self.geometry, fx.POSE, threads=fx.THREADS)
        self.assertTrue(drr.flags.writeable)
        self.assertTrue(drr.flags.c_contiguous)
        self.assertIsNotNone(drr.base)
        expected = drr.copy()
        row = drr[10]
        del drr
        gc.collect()
        self.assertTrue(np.array_equal(row, expected[10]))

    def test_rays_outside_the_slab_warn(self):
        slab = lf.Slab.read(fx.path("slab.nrrd"))
        wide = lf.Geometry.from_conventional(isocenter=self.geometry.isocenter, detector=(96, 96),
                                             spacing=fx.DETECTOR_SPACING)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            drr = lf.drr(slab, wide, fx.POSE)
        self.assertEqual(len(caught), 1)
        self.assertIs(caught[0].category, RuntimeWarning)
        self.assertIn("rays left the light slab", str(caught[0].message))
        self.assertEqual(float(drr[0, 0]), 0.0)

    def test_hu_window_and_ct_box_equal_the_tool(self):
        # A bone-only DRR of the box's voxels (box_mode 'inside'), bit for bit the tool's; less than the whole.
        box = (-60.0, -60.0, -60.0, 60.0, 60.0, 60.0)
        out = fx.path("drr_bone_box.mha")
        fx.lfdrr("drr", "--ct", fx.path("ct.mha"), "--geometry", fx.path("geometry.json"), "--pose",
                 fx.pose_text(fx.POSE), "--threads", fx.THREADS, "--hu-min", 200, "--ct-box",
                 ",".join("%g" % b for b in box), "--box-mode", "inside", "-o", out)
        drr = lf.drr(self.ct, self.geometry, fx.POSE, threads=fx.THREADS, hu_min=200, ct_box=box, box_mode="inside")
        self.assertEqual(drr.tobytes(), fx.read_mha(out).tobytes())
        self.assertEqual(drr.tobytes(), lf.drr(self.ct, self.geometry, fx.POSE, serial=True, hu_min=200, ct_box=box,
                                               box_mode="inside").tobytes())
        full = fx.read_mha(fx.path("drr_rc.mha"))
        self.assertGreater(float(drr.max()), 0.5)
        self.assertLess(float(drr.sum()), 0.5 * float(full.sum()))
        self.assertTrue(np.all(drr <= full + 1e-6))
        # A taper (box_taper, --box-taper): bit for bit the tool's; every pixel at most the hard box's, some less.
        tout = fx.path("drr_bone_box_taper.mha")
        fx.lfdrr("drr", "--ct", fx.path("ct.mha"), "--geometry", fx.path("geometry.json"), "--pose",
                 fx.pose_text(fx.POSE), "--threads", fx.THREADS, "--hu-min", 200, "--ct-box",
                 ",".join("%g" % b for b in box), "--box-mode", "inside", "--box-taper", 10, "-o", tout)
        tapered = lf.drr(self.ct, self.geometry, fx.POSE, threads=fx.THREADS, hu_min=200, ct_box=box,
                         box_mode="inside", box_taper=10)
        self.assertEqual(tapered.tobytes(), fx.read_mha(tout).tobytes())
        self.assertTrue(np.all(tapered <= drr + 1e-6))
        self.assertLess(float(tapered.sum()), float(drr.sum()))
        # In shadow mode (the default) the box does not change the DRR, the window does.
        self.assertEqual(lf.drr(self.ct, self.geometry, fx.POSE, threads=fx.THREADS, ct_box=box).tobytes(),
                         full.tobytes())
        # Bad windows and boxes: lightfielddrr.Error naming the option, as the tool.
        for kwargs, text in (({"hu_min": 300, "hu_max": 200}, "the HU window is empty"),
                             ({"hu_min": float("nan")}, "--hu-min: not a number"),
                             ({"ct_box": (500, 500, 500, 600, 600, 600)}, "lies outside the CT"),
                             ({"ct_box": (0, 0, 0, 0, 10, 10)}, "zero size"),
                             ({"ct_box": (0, 0, 0)}, "ct_box: expected 6 numbers"),
                             ({"ct_box": box, "box_mode": "around"}, "box_mode 'around'"),
                             ({"ct_box": box, "box_taper": 5}, "--box-taper: needs a --ct-box with")):
            with self.assertRaises(lf.Error) as caught:
                lf.drr(self.ct, self.geometry, fx.POSE, **kwargs)
            self.assertIn(text, str(caught.exception))

    def test_bone_slab_records_its_region_and_registration_compares_the_shadow_and_roi(self):
        slab = lf.compute_slab(self.ct, self.geometry, focal_size=(4, 4), image_size=(16, 16), threads=fx.THREADS,
                               hu_min=200, ct_box=(-30, -30, -30, 30, 30, 30))
        self.assertEqual(slab.ct_region, "hu[200,inf] box[-30,-30,-30,30,30,30] shadow")
        self.assertIn('"ct_region"', slab.geometry_json)
        radiograph = fx.read_mha(fx.path("drr_rc.mha"))
        # The whole CT against the bone slab: refused, naming the slab.
        with self.assertRaises(lf.Error) as caught:
            lf.register(radiograph=radiograph, geometry=self.geometry, slab=slab, max_iterations=1)
        self.assertIn("slab: the light slab was computed with the HU window [200, inf]", str(caught.exception))
        # The pixels compared: the ROI (columns 10 to 40, rows 5 to 60) within the box's shadow.
        result = lf.register(radiograph=radiograph, geometry=self.geometry, slab=slab, hu_min=200,
                             ct_box=(-30, -30, -30, 30, 30, 30), roi="10,5,40,60", max_iterations=1)
        shadow = lf.register(radiograph=radiograph, geometry=self.geometry, slab=slab, hu_min=200,
                             ct_box=(-30, -30, -30, 30, 30, 30), max_iterations=1)
        used_shadow = shadow["views"][0]["pixels_used"]
        used = result["views"][0]["pixels_used"]
        self.assertLess(used_shadow, fx.DETECTOR[0] * fx.DETECTOR[1])
        self.assertLess(used, used_shadow)
        self.assertLessEqual(used, 31 * 56)
        with self.assertRaises(lf.Error) as caught:
            lf.register(radiograph=radiograph, geometry=self.geometry, slab=slab, hu_min=200,
                        ct_box=(-30, -30, -30, 30, 30, 30), roi="0,0,70,10", max_iterations=1)
        self.assertIn("lies outside the 64x64 detector", str(caught.exception))


if __name__ == "__main__":
    unittest.main()
