"""lightfielddrr.track(): a cine tracked frame set by frame set, compared with `lfdrr track` on the same frames."""
import csv
import os
import unittest

import numpy as np

import lightfielddrr as lf
import lfdrr_fixtures as fx

# A short motion (superior-inferior and a drift), as the tool's own track test.
POSES = [(0, 0, 0, 0, 0, 0), (0.2, 0, 0.8, 0, 0, 0), (0.4, 0, 1.5, 0, 0, 0)]


class TrackTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        p = fx.path
        fx.lfdrr("phantom", "--size", 48, "-o", p("track_ct.mha"))
        cls.views, cls.frames = [], []
        for gantry in (0, 90):
            g, s = p("track_g%d.json" % gantry), p("track_s%d.nrrd" % gantry)
            fx.lfdrr("geometry", "--gantry", gantry, "--detector", "64x48", "--spacing", 4, "--ct", p("track_ct.mha"),
                     "-o", g)
            fx.lfdrr("slab", "--ct", p("track_ct.mha"), "--geometry", g, "--focal-size", "8x8", "--image-size",
                     "64x48", "--threads", fx.THREADS, "-o", s)
            folder = p("track_v%d" % gantry)
            os.makedirs(folder, exist_ok=True)
            for k, pose in enumerate(POSES):
                fx.lfdrr("drr", "--ct", p("track_ct.mha"), "--geometry", g, "--pose", fx.pose_text(pose), "-o",
                         os.path.join(folder, "f%d.mha" % k))
            geometry = lf.Geometry.read(g)
            cls.views.append(dict(geometry=geometry, slab=lf.Slab.read(s, geometry)))
        # View 1's frames as arrays, view 2's as file paths.
        cls.frames = [(fx.read_mha(p("track_v0/f%d.mha" % k)), p("track_v90/f%d.mha" % k)) for k in range(len(POSES))]
        fx.lfdrr("track", "--xray", p("track_v0"), "--geometry", p("track_g0.json"), "--slab", p("track_s0.nrrd"),
                 "--xray", p("track_v90"), "--geometry", p("track_g90.json"), "--slab", p("track_s90.nrrd"),
                 "--threads", fx.THREADS, "-o", p("track.csv"))
        with open(p("track.csv")) as f:
            cls.cli = list(csv.DictReader(f))

    def test_frames_equal_the_tool(self):
        # A generator of frame sets: taken one at a time, as a camera would give them.
        results = list(lf.track(self.views, (f for f in self.frames), threads=fx.THREADS))
        self.assertEqual(len(results), 3)
        self.assertEqual(len(self.cli), 3)
        for k, (result, row, truth) in enumerate(zip(results, self.cli, POSES)):
            self.assertEqual(result["frame"], k)
            self.assertEqual(result["frame"], int(row["frame"]))
            self.assertEqual(result["status"], "ok")
            self.assertEqual(result["status"], row["status"])
            self.assertEqual(result["reasons"], [])
            self.assertGreater(result["seconds"], 0.0)
            self.assertGreater(result["evaluations"], 0)
            # The same frames through the same library: the tool's pose, as its CSV rounds it (4 decimals).
            for axis, name in enumerate(("tx", "ty", "tz", "rx", "ry", "rz")):
                self.assertAlmostEqual(result["pose"][axis], float(row[name]), delta=0.5e-4 + 1e-9)
            couch = result["couch"]
            for key in ("lateral_mm", "longitudinal_mm", "vertical_mm", "pitch_deg", "roll_deg", "yaw_deg"):
                self.assertAlmostEqual(couch[key], float(row["couch_" + key]), delta=0.5e-4 + 1e-9)
            self.assertEqual("yes" if couch["within_tolerance"] else "no", row["couch_within_tolerance"])
            # Against the truth: on this coarse phantom (8.3 mm voxels, 4 mm pixels) within 0.3 mm on tx and tz.
            self.assertLess(abs(result["pose"][0] - truth[0]), 0.3)
            self.assertLess(abs(result["pose"][2] - truth[2]), 0.3)

    def test_a_bad_frame_is_refused_in_one_line(self):
        bad = [self.frames[0], self.frames[1], (np.zeros((3, 3), np.float32), self.frames[2][1])]
        tracked = lf.track(self.views, bad, threads=fx.THREADS)
        got = [next(tracked), next(tracked)]
        self.assertEqual([r["frame"] for r in got], [0, 1])
        with self.assertRaises(lf.Error) as raised:
            next(tracked)
        message = str(raised.exception)
        self.assertIn("frames[2][0]: the array's shape is 3x3", message)
        self.assertEqual(message.count("\n"), 0)
        # A frame set of one radiograph for two views, and a file that is not an image.
        not_image = fx.path("track_not_an_image.mha")
        with open(not_image, "w") as f:
            f.write("not an image\n")
        for frames, expected in (([self.frames[0][:1]], "frames[0]: give a sequence of 2 radiographs"),
                                 ([(self.frames[0][0], not_image)], "frame 1 of view 2 (" + not_image)):
            with self.assertRaises(lf.Error) as raised:
                list(lf.track(self.views, frames, threads=fx.THREADS))
            self.assertIn(expected, str(raised.exception))
            self.assertEqual(str(raised.exception).count("\n"), 0)

    def test_couch_is_register_s_couch(self):
        # One couch writer: a tracked frame's couch has RESULT.json's keys, as register() gives them.
        frame = next(lf.track(self.views, self.frames[:1], threads=fx.THREADS, tolerance=(1.5, 0.5)))
        registered = lf.register(views=[dict(self.views[0], radiograph=fx.read_mha(fx.path("track_v0/f0.mha")))],
                                 threads=fx.THREADS, tolerance=(1.5, 0.5))
        self.assertEqual(sorted(frame["couch"]), sorted(registered["couch"]))
        self.assertEqual(frame["couch"]["patient_position"], registered["couch"]["patient_position"])
        self.assertEqual((frame["couch"]["tolerance_mm"], frame["couch"]["tolerance_deg"]), (1.5, 0.5))

    def test_stream_lines(self):
        # The rule `lfdrr track --stream` reads: tabs between a line's paths, spaces kept, a final CR dropped.
        self.assertEqual(lf.parse_track_line("a b/f0.mha\tc/f0.mha\r", 2), ["a b/f0.mha", "c/f0.mha"])
        self.assertEqual(lf.parse_track_line("", 2), [])
        with self.assertRaises(lf.Error) as raised:
            lf.parse_track_line("a.mha b.mha", 2, frame_set=3, line_number=5)
        self.assertEqual(str(raised.exception), "frame set 4 (line 5 of the stream): 1 path for 2 views: give one "
                                                "frame path per view, in the views' order, separated by tabs")

    def test_bad_views_are_refused(self):
        for kwargs, expected in ((dict(views=[]), "views: the list is empty"),
                                 (dict(views=[dict(self.views[0], colour=1)]), "views[0]: unknown key 'colour'"),
                                 (dict(views=[dict(self.views[0], whole_slab=None)]),
                                  "views[0]: unknown key 'whole_slab'"),
                                 (dict(views=[dict(geometry=self.views[0]["geometry"])]), "slab"),
                                 (dict(views=[dict(slab=self.views[0]["slab"])]), "views[0]: geometry is required"),
                                 (dict(views=[1]), "views[0]: each view is a dict with geometry"),
                                 (dict(views=self.views, jump=[1.0]), "jump: give (mm, degrees)")):
            with self.assertRaises(lf.Error) as raised:
                lf.track(frames=[], threads=fx.THREADS, **kwargs)
            self.assertIn(expected, str(raised.exception))
            self.assertEqual(str(raised.exception).count("\n"), 0)


if __name__ == "__main__":
    unittest.main()
