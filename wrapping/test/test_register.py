"""2D-3D registration from Python against `lfdrr register` on the same inputs."""
import unittest
import zlib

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
                 fx.path(name + "_drr.mha"), *args, statuses=(0, 4))  # one view: its depth weak, exit 4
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
        self.assertEqual(python["status"], cli["status"])  # "ok", or "at-range-limit" with its reasons
        self.assertEqual(list(python["status_reasons"]), cli["status_reasons"])
        self.assertEqual(python["couch"], cli["couch"])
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

    def test_pyramid_equals_the_tool(self):
        cli, cli_drr = self.cli("register_lf_pyramid", "--slab", fx.path("slab.nrrd"), "--pyramid", "2,1")
        python = lf.register(self.xray, self.geometry, slab=self.slab, pyramid="2,1", threads=fx.THREADS)
        self.assertSameResult(python, cli, cli_drr)
        self.assertEqual(cli["pyramid"], [2, 1])
        self.assertEqual(python["pyramid"], [2, 1])
        # Within +/-5 the automatic pyramid is the full resolution alone.
        self.assertEqual(lf.register(self.xray, self.geometry, slab=self.slab, threads=fx.THREADS)["pyramid"], [1])
        with self.assertRaises(lf.Error) as raised:
            lf.register(self.xray, self.geometry, slab=self.slab, pyramid="2,4,1")
        self.assertIn("pyramid: the shrink factors must fall", str(raised.exception))

    def test_restarts_equal_the_tool(self):
        # Local restarts: the tool's answer to the bit, more DRRs than without, a cost never above it.
        cli, cli_drr = self.cli("register_lf_restarts", "--slab", fx.path("slab.nrrd"), "--metric", "gc",
                                "--restarts", "1.5")
        python = lf.register(self.xray, self.geometry, slab=self.slab, metric="gc", threads=fx.THREADS,
                             restarts=1.5)
        self.assertSameResult(python, cli, cli_drr)
        plain = lf.register(self.xray, self.geometry, slab=self.slab, metric="gc", threads=fx.THREADS)
        self.assertGreater(python["evaluations"], plain["evaluations"])
        self.assertLessEqual(python["cost"], plain["cost"])
        for bad in (-1.0, 11.0, float("nan")):
            with self.assertRaises(lf.Error) as raised:
                lf.register(self.xray, self.geometry, slab=self.slab, restarts=bad)
            self.assertIn("restartDegrees must be from 0", str(raised.exception))
        # Rounds of restarts, as --restart-rounds: the tool's answer to the bit, a cost never above one round's.
        cli, cli_drr = self.cli("register_lf_rounds", "--slab", fx.path("slab.nrrd"), "--metric", "gc",
                                "--restarts", "1.5", "--restart-rounds", "3")
        rounds = lf.register(self.xray, self.geometry, slab=self.slab, metric="gc", threads=fx.THREADS,
                             restarts=1.5, restart_rounds=3)
        self.assertSameResult(rounds, cli, cli_drr)
        self.assertLessEqual(rounds["cost"], python["cost"])
        self.assertGreaterEqual(rounds["evaluations"], python["evaluations"])
        for bad in (0, 11):
            with self.assertRaises(lf.Error) as raised:
                lf.register(self.xray, self.geometry, slab=self.slab, restarts=1.5, restart_rounds=bad)
            self.assertIn("restartRounds must be from 1 to 10", str(raised.exception))
        # Steps of restarts, as --restart-steps: the tool's answer to the bit, a cost never above no restarts'.
        cli, cli_drr = self.cli("register_lf_steps", "--slab", fx.path("slab.nrrd"), "--metric", "gc",
                                "--restarts", "1.5", "--restart-steps", "2")
        steps = lf.register(self.xray, self.geometry, slab=self.slab, metric="gc", threads=fx.THREADS,
                            restarts=1.5, restart_steps=2)
        self.assertSameResult(steps, cli, cli_drr)
        self.assertLessEqual(steps["cost"], plain["cost"])
        self.assertGreater(steps["evaluations"], plain["evaluations"])
        for bad in (0, 5):
            with self.assertRaises(lf.Error) as raised:
                lf.register(self.xray, self.geometry, slab=self.slab, restarts=1.5, restart_steps=bad)
            self.assertIn("restartSteps must be from 1 to 4", str(raised.exception))

    def test_the_couch_correction_undoes_the_pose(self):
        # Head first supine (the fixtures' geometry): LPS = M t with x = X_t, y = -Z_t, z = Y_t; the correction is
        # M^T (-R^T t) and M^T R^T M = R_z(yaw) R_y(roll) R_x(pitch), computed here with NumPy.
        result = lf.register(self.xray, self.geometry, slab=self.slab, threads=fx.THREADS, tolerance=(50, 45))
        couch = result["couch"]
        t, angles = np.array(result["pose"][:3]), np.radians(result["pose"][3:])

        def rot(axis, a):
            c, s = np.cos(a), np.sin(a)
            i, j = [(1, 2), (2, 0), (0, 1)][axis]
            r = np.eye(3)
            r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
            return r

        r = rot(2, angles[2]) @ rot(1, angles[1]) @ rot(0, angles[0])
        m = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)
        move = m.T @ (-r.T @ t)
        q = m.T @ r.T @ m
        np.testing.assert_allclose([couch["lateral_mm"], couch["longitudinal_mm"], couch["vertical_mm"]], move,
                                   atol=1e-9)
        np.testing.assert_allclose([couch["pitch_deg"], couch["roll_deg"], couch["yaw_deg"]],
                                   np.degrees([np.arctan2(q[2, 1], q[2, 2]), -np.arcsin(q[2, 0]),
                                               np.arctan2(q[1, 0], q[0, 0])]), atol=1e-9)
        self.assertEqual(couch["patient_position"], "HFS")
        self.assertEqual(couch["couch_deg"], 0.0)
        self.assertEqual((couch["tolerance_mm"], couch["tolerance_deg"]), (50.0, 45.0))
        self.assertTrue(couch["within_tolerance"])
        tight = lf.register(self.xray, self.geometry, slab=self.slab, threads=fx.THREADS, tolerance=(0.01, 0.01))
        self.assertFalse(tight["couch"]["within_tolerance"])
        with self.assertRaisesRegex(lf.Error, "tolerance must be positive"):
            lf.register(self.xray, self.geometry, slab=self.slab, tolerance=(0, 1))
        with self.assertRaisesRegex(lf.Error, "tolerance: give"):
            lf.register(self.xray, self.geometry, slab=self.slab, tolerance=(1,))

    def test_radiograph_read_from_the_file(self):
        xray = lf.read_radiograph(fx.path("drr_rc.mha"))
        self.assertEqual(xray.tobytes(), self.xray.tobytes())
        # A float64 array is converted to the same float32 pixels.
        a = lf.register(xray.astype(np.float64), self.geometry, slab=self.slab, threads=fx.THREADS)
        b = lf.register(self.xray, self.geometry, slab=self.slab, threads=fx.THREADS)
        self.assertEqual(a["pose"], b["pose"])

    def test_an_answer_at_the_range_limit_says_so(self):
        far = lf.drr(self.ct, self.geometry, (0, 0, 8, 0, 0, 0), threads=fx.THREADS)
        result = lf.register(far, self.geometry, ct=self.ct, metric="cc", threads=fx.THREADS)
        self.assertEqual(result["status"], "at-range-limit")
        self.assertTrue(any(reason.startswith("tz = ") for reason in result["status_reasons"]),
                        result["status_reasons"])


class TwoViewsTest(unittest.TestCase):
    """views=[...]: the AP view of the fixtures and a lateral one, registered at one pose."""

    @classmethod
    def setUpClass(cls):
        p = fx.path
        fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", 90, "--detector", "%dx%d" % fx.DETECTOR,
                 "--spacing", fx.DETECTOR_SPACING, "--ct", p("ct.mha"), "-o", p("lateral.json"))
        fx.lfdrr("slab", "--ct", p("ct.mha"), "--geometry", p("lateral.json"), "--focal-size",
                 "%dx%d" % fx.FOCAL_SIZE, "--image-size", "%dx%d" % fx.IMAGE_SIZE, "--threads", fx.THREADS, "-o",
                 p("lateral.nrrd"))
        fx.lfdrr("drr", "--ct", p("ct.mha"), "--geometry", p("lateral.json"), "--pose", fx.pose_text(fx.POSE),
                 "--threads", fx.THREADS, "-o", p("lateral_rc.mha"))
        cls.ap = lf.Geometry.read(p("geometry.json"))
        cls.lateral = lf.Geometry.read(p("lateral.json"))
        cls.views = [
            dict(radiograph=lf.read_radiograph(p("drr_rc.mha")), geometry=cls.ap,
                 slab=lf.Slab.read(p("slab.nrrd"), cls.ap)),
            dict(radiograph=lf.read_radiograph(p("lateral_rc.mha")), geometry=cls.lateral,
                 slab=lf.Slab.read(p("lateral.nrrd"), cls.lateral)),
        ]

    def test_two_views_equal_the_tool(self):
        p = fx.path
        fx.lfdrr("register", "--xray", p("drr_rc.mha"), "--geometry", p("geometry.json"), "--slab", p("slab.nrrd"),
                 "--xray", p("lateral_rc.mha"), "--geometry", p("lateral.json"), "--slab", p("lateral.nrrd"),
                 "--metric", "gc", "--threads", fx.THREADS, "--true-pose", fx.pose_text(fx.POSE), "-o",
                 p("two.json"), "--drr-out", p("two_ap.mha"), "--drr-out", p("two_lateral.mha"))
        cli = fx.read_json("two.json")
        python = lf.register(views=self.views, metric="gc", threads=fx.THREADS)
        self.assertEqual(list(python["pose"]), cli["pose"])
        self.assertEqual(python["cost"], cli["cost"])
        self.assertEqual(python["evaluations"], cli["evaluations"])
        self.assertEqual(len(python["views"]), 2)
        for k, name in enumerate(("two_ap.mha", "two_lateral.mha")):
            self.assertEqual(python["views"][k]["similarity"], cli["views"][k]["similarity"])
            self.assertEqual(python["views"][k]["pixels_used"], fx.DETECTOR[0] * fx.DETECTOR[1])
            self.assertEqual(python["views"][k]["drr"].tobytes(), fx.read_mha(p(name)).tobytes())
        self.assertEqual(python["drr"].tobytes(), python["views"][0]["drr"].tobytes())
        self.assertLess(cli["xi_percent"], 2.0)

    def test_whole_ct_first_equals_the_tool(self):
        # The whole CT first (its slabs), then the bone from its answer (slabs from 200 HU): the tool's answer to the
        # bit, its first registration in the dict as in RESULT.json.
        p = fx.path
        cli_args = []
        views = []
        for k, (geometry, xray, whole) in enumerate((("geometry.json", "drr_rc.mha", "slab.nrrd"),
                                                     ("lateral.json", "lateral_rc.mha", "lateral.nrrd"))):
            fx.lfdrr("slab", "--ct", p("ct.mha"), "--geometry", p(geometry), "--focal-size", "%dx%d" % fx.FOCAL_SIZE,
                     "--image-size", "%dx%d" % fx.IMAGE_SIZE, "--threads", fx.THREADS, "--hu-min", 200, "-o",
                     p("bone%d.nrrd" % k))
            cli_args += ["--xray", p(xray), "--geometry", p(geometry), "--slab", p("bone%d.nrrd" % k),
                         "--whole-slab", p(whole)]
            view = self.views[k]
            views.append(dict(view, slab=lf.Slab.read(p("bone%d.nrrd" % k), view["geometry"]),
                              whole_slab=view["slab"]))
        fx.lfdrr("register", *cli_args, "--hu-min", 200, "--whole-ct-first", "mi+gc", "--metric", "gc",
                 "--threads", fx.THREADS, "-o", p("whole_first.json"), statuses=(0, 3, 4))
        cli = fx.read_json("whole_first.json")
        python = lf.register(views=views, metric="gc", hu_min=200, whole_ct_first="mi+gc", threads=fx.THREADS)
        self.assertEqual(list(python["pose"]), cli["pose"])
        self.assertEqual(python["evaluations"], cli["evaluations"])
        # With a CT region and no metric the default is gc (RegistrationSettings::DefaultMetricNameFor).
        default = lf.register(views=views, hu_min=200, whole_ct_first="mi+gc", threads=fx.THREADS)
        self.assertEqual(default["metric"], "gc")
        self.assertEqual(list(default["pose"]), cli["pose"])
        first = dict(python["whole_ct_first"])
        self.assertEqual(first["metric"], "mi+gc")
        for key in ("pose", "region_start", "evaluations", "iterations", "status", "pyramid"):
            self.assertEqual(first[key], cli["whole_ct_first"][key], key)
        whole = lf.register(views=self.views, metric="mi+gc", threads=fx.THREADS)
        self.assertEqual(list(first["pose"]), list(whole["pose"]))
        with self.assertRaises(lf.Error) as raised:
            lf.register(views=[dict(v, whole_slab=None) for v in views], hu_min=200, whole_ct_first="mi+gc")
        self.assertIn("(--whole-slab)", str(raised.exception))
        with self.assertRaises(lf.Error) as raised:
            lf.register(views=self.views, whole_ct_first="mi+gc")
        self.assertIn("wholeCTFirst (--whole-ct-first): a first registration of the whole CT needs a region",
                      str(raised.exception))

    def test_intensities_register_as_line_integrals(self):
        line = lf.register(views=self.views, threads=fx.THREADS, collimator=False)
        counts = [dict(v, radiograph=4000.0 * np.exp(-v["radiograph"].astype(np.float64))) for v in self.views]
        intensity = lf.register(views=counts, threads=fx.THREADS, xray_type="intensity", i0=4000.0,
                                collimator=False)
        self.assertEqual(intensity["radiograph_type"], "intensity")
        self.assertEqual(intensity["views"][1]["i0"], 4000.0)
        # -ln(I / I0) gives the line integrals back to float rounding: the same pose to 0.05 mm or degree.
        np.testing.assert_allclose(intensity["pose"], line["pose"], atol=0.05)

    def test_a_mask_leaves_pixels_out(self):
        mask = np.zeros((fx.DETECTOR[1], fx.DETECTOR[0]), dtype=np.uint8)
        mask[:, 16:48] = 1
        result = lf.register(views=[dict(self.views[0], mask=mask), self.views[1]], threads=fx.THREADS)
        self.assertEqual(result["views"][0]["pixels_used"], 32 * fx.DETECTOR[1])
        self.assertEqual(result["views"][1]["pixels_used"], fx.DETECTOR[0] * fx.DETECTOR[1])

    def test_bad_views_are_refused(self):
        cases = [
            (dict(views=[]), "views: the list is empty"),
            (dict(views=[dict(self.views[0], colour=1)]), "views[0]: unknown key 'colour'"),
            (dict(views=[dict(geometry=self.ap)]), "views[0]: radiograph and geometry are required"),
            (dict(views=self.views, radiograph=self.views[0]["radiograph"]), "not both"),
            (dict(views=[self.views[0], self.views[0]]), "views 1 and 2 have the same geometry"),
            (dict(views=[self.views[0], dict(self.views[1], slab=None)]), "either every view has a light slab"),
            (dict(views=[dict(self.views[0], mask=np.ones((3, 3)))]), "views[0]['mask']: the array's shape is 3x3"),
            (dict(views=[dict(self.views[0], mask=np.zeros((fx.DETECTOR[1], fx.DETECTOR[0])))]),
             "views[0]['mask']: the mask is empty"),
            (dict(views=[dict(self.views[0], weight=-1.0)]), "the weight must be a positive number"),
            (dict(views=self.views, xray_type="counts"), "'line-integral' or 'intensity'"),
            (dict(views=self.views, metric="gd"), "'cc', 'mi', 'gc' or 'pgc'"),
        ]
        for kwargs, message in cases:
            with self.assertRaises(lf.Error) as raised:
                lf.register(threads=fx.THREADS, **kwargs)
            self.assertIn(message, str(raised.exception))
            self.assertEqual(str(raised.exception).count("\n"), 0)


if __name__ == "__main__":
    unittest.main()


def write_mha(file_name, volume, spacing, origin):
    """A (z, y, x) float32 volume as an uncompressed MetaImage, identity direction."""
    header = ("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
              "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = %g %g %g\nElementSpacing = %g %g %g\n"
              "DimSize = %d %d %d\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n"
              % (origin[0], origin[1], origin[2], spacing, spacing, spacing,
                 volume.shape[2], volume.shape[1], volume.shape[0]))
    with open(file_name, "wb") as f:
        f.write(header.encode())
        f.write(volume.astype("<f4").tobytes())


class MarkersTest(unittest.TestCase):
    """register(markers=..., method=...) against `lfdrr register --markers --method` on the same files."""

    POSE = (6.0, -5.0, 4.0, 1.5, -1.0, 1.0)

    @classmethod
    def setUpClass(cls):
        fx.lfdrr("phantom", "--size", "96", "--fov", "96", "-o", fx.path("mk_body.mha"))
        # The phantom's voxels (compressed 16-bit MetaImage): 1 mm, centred on the origin; markers of
        # 2 x 2 x 2 voxels (8 mm^3) about the centre, saturated in the planning CT, gold-like (80000 HU) in the
        # anatomy the radiographs show.
        with open(fx.path("mk_body.mha"), "rb") as f:
            data = f.read()
        raw = data[data.index(b"ElementDataFile = LOCAL\n") + len(b"ElementDataFile = LOCAL\n"):]
        volume = np.frombuffer(zlib.decompress(raw), dtype="<i2").reshape(96, 96, 96).astype(np.float32)
        cls.seeds = [(60, 40, 38), (35, 55, 58), (55, 62, 33), (40, 37, 62)]  # (x, y, z) indices
        planning, anatomy = volume.copy(), volume.copy()
        cls.points = []
        for x, y, z in cls.seeds:
            planning[z:z + 2, y:y + 2, x:x + 2] = 3071.0
            anatomy[z:z + 2, y:y + 2, x:x + 2] = 80000.0
            cls.points.append((x + 0.5 - 47.5, y + 0.5 - 47.5, z + 0.5 - 47.5))
        write_mha(fx.path("mk_planning.mha"), planning, 1.0, (-47.5, -47.5, -47.5))
        write_mha(fx.path("mk_anatomy.mha"), anatomy, 1.0, (-47.5, -47.5, -47.5))
        cls.views = []
        cls.args = []
        for gantry in ("0", "90"):
            g, x = fx.path("mk_g%s.json" % gantry), fx.path("mk_x%s.mha" % gantry)
            fx.lfdrr("geometry", "--gantry", gantry, "--detector", "160x160", "--spacing", "0.8", "--ct",
                     fx.path("mk_planning.mha"), "-o", g)
            fx.lfdrr("drr", "--ct", fx.path("mk_anatomy.mha"), "--geometry", g, "--pose", fx.pose_text(cls.POSE),
                     "-o", x)
            cls.views.append({"radiograph": fx.read_mha(x), "geometry": lf.Geometry.read(g)})
            cls.args += ["--xray", x, "--geometry", g]
        cls.planning = lf.read_ct(fx.path("mk_planning.mha"))

    def test_markers_alone_as_the_tool(self):
        python = lf.register(views=self.views, ct=self.planning, markers="auto", method="markers")
        fx.lfdrr("register", *self.args, "--ct", fx.path("mk_planning.mha"), "--markers", "auto", "--method",
                 "markers", "-o", fx.path("mk_markers.json"))
        cli = fx.read_json("mk_markers.json")
        self.assertEqual(python["registration_method"], "markers")
        self.assertEqual(python["method"], "markers")
        self.assertEqual(list(python["pose"]), cli["pose"])
        self.assertEqual(python["markers"], cli["markers"])
        self.assertEqual(python["degrees_of_freedom"], 6)
        self.assertIsNone(python["drr"])
        self.assertEqual(len(python["markers"]), 4)
        for m in python["markers"]:
            self.assertFalse(m["moved"])
            self.assertIsNotNone(m["views"][0])
            self.assertIsNotNone(m["views"][1])
        # Found to about half a pixel (0.3 mm at the isocenter): translations to 0.3 mm.
        for a in range(3):
            self.assertLess(abs(python["pose"][a] - self.POSE[a]), 0.3)
        # The points as a list: the same markers, the same pose.
        listed = lf.register(views=self.views, ct=self.planning, markers=self.points, method="markers")
        self.assertEqual(len(listed["markers"]), 4)
        for a in range(3):
            self.assertLess(abs(listed["pose"][a] - self.POSE[a]), 0.3)

    def test_markers_refused_in_one_line(self):
        with self.assertRaises(Exception) as e:
            lf.register(views=self.views, ct=self.planning, method="markers")
        self.assertIn("needs markers=", str(e.exception))
        with self.assertRaises(Exception) as e:
            lf.register(views=self.views, ct=self.planning, markers=[(500, 500, 500), (510, 500, 500)],
                        method="markers")
        self.assertIn("lies outside the CT", str(e.exception))
        self.assertNotIn("\n", str(e.exception))
        with self.assertRaises(Exception) as e:
            lf.register(views=self.views, markers="auto", method="markers")
        self.assertIn("ct=", str(e.exception))
        # 'auto' keeps markers at most marker_max_length mm long (these 2 mm cubes measure 2 to 3.5 mm), inside
        # ct_box where one is given, as the tool's --marker-max-length and --ct-box.
        with self.assertRaises(Exception) as e:
            lf.register(views=self.views, ct=self.planning, markers="auto", method="markers", marker_max_length=1.5)
        self.assertIn("4 longer than 1.5 mm", str(e.exception))
        self.assertNotIn("\n", str(e.exception))
        with self.assertRaises(Exception) as e:
            lf.register(views=self.views, ct=self.planning, markers="auto", method="markers",
                        ct_box=(30, 30, 30, 40, 40, 40))
        self.assertIn("4 outside the box", str(e.exception))
