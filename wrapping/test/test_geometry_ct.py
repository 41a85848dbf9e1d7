"""CT volumes and projection geometries from Python against the files the lfdrr tool writes."""
import gc
import json
import os
import tempfile
import unittest

import numpy as np

import lightfielddrr as lf
import lfdrr_fixtures as fx


class GeometryAndCTTest(unittest.TestCase):
    def test_phantom_equals_the_tools_file(self):
        ct = lf.phantom(size=fx.PHANTOM_SIZE)
        cli = lf.read_ct(fx.path("ct.mha"))
        self.assertEqual(ct.size, (fx.PHANTOM_SIZE,) * 3)
        self.assertEqual(ct.array.shape, (fx.PHANTOM_SIZE,) * 3)
        self.assertEqual(ct.array.dtype, np.float32)
        self.assertTrue(np.array_equal(ct.array, cli.array))
        self.assertEqual(ct.spacing, cli.spacing)
        self.assertEqual(ct.origin, cli.origin)
        self.assertTrue(np.array_equal(ct.direction, np.eye(3)))
        # HU: air outside the body, bone inside.
        self.assertEqual(float(ct.array[0, 0, 0]), -1000.0)
        self.assertGreater(float(ct.array.max()), 300.0)

    def test_geometry_equals_the_tools_file(self):
        ct = lf.read_ct(fx.path("ct.mha"))
        g = lf.Geometry.from_conventional(sad=1000, sid=1500, gantry=0, isocenter=ct, detector=fx.DETECTOR,
                                          spacing=fx.DETECTOR_SPACING)
        with open(fx.path("geometry.json")) as f:
            self.assertEqual(json.loads(g.to_json()), json.load(f))
        read = lf.Geometry.read(fx.path("geometry.json"))
        self.assertEqual(read.to_json(), g.to_json())
        self.assertEqual(g.size, fx.DETECTOR)
        self.assertEqual(g.spacing, (fx.DETECTOR_SPACING, fx.DETECTOR_SPACING))
        self.assertEqual(g.isocenter, ct.center)
        self.assertEqual(g.source, (ct.center[0], ct.center[1] - 1000.0, ct.center[2]))
        self.assertEqual(g.u, (1.0, 0.0, 0.0))
        self.assertEqual(g.v, (0.0, 0.0, -1.0))
        self.assertEqual(g.pixel_center(0, 0), g.detector_origin)

    def test_geometry_write_and_read(self):
        g = lf.Geometry.from_conventional(gantry=90, isocenter=(1.5, -2, 3), detector=(32, 16), spacing=(1, 2))
        with tempfile.TemporaryDirectory() as folder:
            name = os.path.join(folder, "g.json")
            g.write(name)
            self.assertEqual(lf.Geometry.read(name).to_json(), g.to_json())
        self.assertEqual(lf.Geometry.from_json(g.to_json()).to_json(), g.to_json())
        self.assertEqual(g.size, (32, 16))
        self.assertAlmostEqual(g.source[0], 1.5 + 1000.0, places=9)

    def test_patient_position_and_couch_equal_the_tool(self):
        with tempfile.TemporaryDirectory() as folder:
            name = os.path.join(folder, "g.json")
            fx.lfdrr("geometry", "--gantry", 90, "--isocenter", "1.5,-2,3", "--detector", "32x16", "--spacing", "1,2",
                     "--patient-position", "HFDL", "--couch", 15, "-o", name)
            g = lf.Geometry.from_conventional(gantry=90, isocenter=(1.5, -2, 3), detector=(32, 16), spacing=(1, 2),
                                              patient_position="HFDL", couch=15)
            with open(name) as f:
                self.assertEqual(json.loads(g.to_json()), json.load(f))
        self.assertEqual((g.patient_position, g.couch), ("HFDL", 15.0))
        # HFDL, the left side down: the room's up (gantry 0's source) is the patient's right (-x).
        up = lf.Geometry.from_conventional(isocenter=(0, 0, 0), detector=(8, 8), patient_position="HFDL")
        np.testing.assert_allclose(up.source, (-1000.0, 0.0, 0.0), atol=1e-9)
        plain = lf.Geometry.from_conventional(isocenter=(0, 0, 0), detector=(8, 8))
        self.assertEqual((plain.patient_position, plain.couch), ("HFS", 0.0))
        with self.assertRaisesRegex(lf.Error, "patient_position: 'supine' is not a patient position"):
            lf.Geometry.from_conventional(isocenter=(0, 0, 0), patient_position="supine")
        with self.assertRaisesRegex(lf.Error, "couch must be a number within"):
            lf.Geometry.from_conventional(isocenter=(0, 0, 0), couch=float("nan"))

    def test_pose_matrix(self):
        g = lf.Geometry.read(fx.path("geometry.json"))
        self.assertTrue(np.array_equal(g.pose_matrix((0,) * 6), np.eye(4)))
        m = g.pose_matrix((1, 2, 3, 0, 0, 0))
        self.assertTrue(np.array_equal(m[:3, 3], [1, 2, 3]))
        # 90 degrees about z through the isocenter: x goes to y.
        c = np.array(g.isocenter)
        m = g.pose_matrix((0, 0, 0, 0, 0, 90))
        moved = m[:3, :3] @ (c + [1, 0, 0]) + m[:3, 3]
        self.assertTrue(np.allclose(moved, c + [0, 1, 0], atol=1e-12))

    def test_ct_from_numpy_shares_memory(self):
        cli = lf.read_ct(fx.path("ct.mha"))
        voxels = np.ascontiguousarray(cli.array.copy())
        ct = lf.CT(voxels, spacing=cli.spacing, origin=cli.origin, direction=cli.direction)
        self.assertTrue(np.shares_memory(ct.array, voxels))
        self.assertEqual(ct.size, (voxels.shape[2], voxels.shape[1], voxels.shape[0]))
        self.assertEqual(ct.spacing, cli.spacing)
        # Another dtype is converted once, to the same values.
        converted = lf.CT(voxels.astype(np.float64), spacing=cli.spacing, origin=cli.origin)
        self.assertFalse(np.shares_memory(converted.array, voxels))
        self.assertTrue(np.array_equal(converted.array, voxels))

    def test_views_keep_their_owner_alive(self):
        ct = lf.phantom(size=16)
        view = ct.array
        expected = view.copy()
        self.assertFalse(view.flags.writeable)
        self.assertIs(view.base, ct)
        del ct
        gc.collect()
        junk = [np.full(16 ** 3, 7.0, dtype=np.float32) for _ in range(20)]
        self.assertTrue(np.array_equal(view, expected))
        del junk
        voxels = np.arange(8 * 9 * 10, dtype=np.float32).reshape(8, 9, 10)
        ct = lf.CT(voxels)
        del voxels
        gc.collect()
        self.assertEqual(float(ct.array[7, 8, 9]), 719.0)


if __name__ == "__main__":
    unittest.main()
