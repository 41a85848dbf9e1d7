"""2D-3D registration from Python against `lfdrr register` on the same inputs."""
import unittest

import numpy as np

import lightfielddrr as lf
import lfdrr_fixtures as fx


class RegisterTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ct = lf.read_ct(fx.path("ct.mha"))
        cls.geometry = lf.Geometry.read(fx.path("geometry.json"))
        cls.slab = lf.Slab.read(fx.path("slab.nrrd"), cls.geometry)
        # The radiograph as a NumPy array, rendered in Python (bit-identical to drr_rc.mha, see test_drr).
        cls.xray = lf.drr(cls.ct, cls.geometry, fx.POSE, threads=fx.THREADS)

    def cli(self, name, *args):
        fx.lfdrr("register", "--xray", fx.path("drr_rc.mha"), "--geometry", fx.path("geometry.json"), "--threads",
                 fx.THREADS, "--true-pose", fx.pose_text(fx.POSE), "-o", fx.path(name + ".json"), "--drr-out",
                 fx.path(name + "_drr.mha"), *args)
        return fx.read_json(name + ".json"), fx.read_mha(fx.path(name + "_drr.mha"))

    def assertSameResult(self, python, cli, cli_drr):
        self.assertEqual(list(python["pose"]), cli["pose"])
        self.assertEqual(python["cost"], cli["cost"])
        self.assertEqual(python["evaluations"], cli["evaluations"])
        self.assertEqual(python["iterations"], cli["iterations"])
        self.assertEqual(python["metric"], cli["metric"])
        self.assertEqual(python["method"], cli["method"])
        self.assertEqual(list(python["initial_pose"]), cli["initial_pose"])
        self.assertEqual(list(python["range"]), cli["range"])
        self.assertEqual(lf.total_error(fx.POSE, python["pose"], python["range"]), cli["xi_percent"])
        self.assertEqual(python["drr"].shape, (fx.DETECTOR[1], fx.DETECTOR[0]))
        self.assertEqual(python["drr"].tobytes(), cli_drr.tobytes())
        self.assertGreater(python["evaluations"], 20)
        # Moved off the initial pose, towards the truth.
        self.assertNotEqual(list(python["pose"]), [0.0] * 6)
        self.assertLess(cli["xi_percent"], lf.total_error(fx.POSE, (0,) * 6))

    def test_light_field_mi_equals_the_tool(self):
        cli, cli_drr = self.cli("register_lf_mi", "--slab", fx.path("slab.nrrd"), "--metric", "mi")
        python = lf.register(self.xray, self.geometry, slab=self.slab, metric="mi", threads=fx.THREADS)
        self.assertSameResult(python, cli, cli_drr)
        self.assertEqual(python["method"], "light field")

    def test_ray_cast_cc_from_a_start_pose_equals_the_tool(self):
        init = (1.0, 0.0, -1.0, 0.0, 0.0, 0.5)
        cli, cli_drr = self.cli("register_rc_cc", "--ct", fx.path("ct.mha"), "--metric", "cc", "--init",
                                fx.pose_text(init), "--range", "4,4,4,3,3,3", "--max-iterations", "3")
        python = lf.register(self.xray, self.geometry, ct=self.ct, metric="cc", init=init,
                             range=(4, 4, 4, 3, 3, 3), threads=fx.THREADS, max_iterations=3)
        self.assertSameResult(python, cli, cli_drr)
        self.assertEqual(python["method"], "ray cast")

    def test_light_field_corrected_by_ray_casts_equals_the_tool(self):
        cli, cli_drr = self.cli("register_lfc_mi", "--slab", fx.path("slab.nrrd"), "--ct", fx.path("ct.mha"))
        python = lf.register(self.xray, self.geometry, ct=self.ct, slab=self.slab, threads=fx.THREADS)
        self.assertSameResult(python, cli, cli_drr)
        self.assertEqual(python["method"], "light field + RC correction")
        self.assertEqual(python["correction_rounds"], cli["correction_rounds"])
        self.assertGreaterEqual(python["correction_rounds"], 1)

    def test_radiograph_read_from_the_file(self):
        xray = lf.read_radiograph(fx.path("drr_rc.mha"))
        self.assertEqual(xray.tobytes(), self.xray.tobytes())
        # A float64 array is converted to the same float32 pixels.
        a = lf.register(xray.astype(np.float64), self.geometry, slab=self.slab, threads=fx.THREADS)
        b = lf.register(self.xray, self.geometry, slab=self.slab, threads=fx.THREADS)
        self.assertEqual(a["pose"], b["pose"])


if __name__ == "__main__":
    unittest.main()
