"""DICOM RT Images written by `lfdrr drr -o X.dcm`, checked by tools nobody here wrote: dciodvfy (dicom3tools)
reports no error, and pydicom reads back the geometry tags and the path integrals (within half a rescale slope of
the float DRR the tool writes as MetaImage)."""
import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np
import pydicom

import lfdrr_fixtures as fx

RT_IMAGE_STORAGE = "1.2.840.10008.5.1.4.1.1.481.1"


class RTImageTest(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.ct = fx.path("ct.mha")

    def tearDown(self):
        self.folder.cleanup()

    def name(self, n):
        return os.path.join(self.folder.name, n)

    def geometry(self, gantry, detector=(48, 40), spacing="5,4"):
        out = self.name("g%g.json" % gantry)
        fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", gantry, "--detector", "%dx%d" % detector,
                 "--spacing", spacing, "--ct", self.ct, "-o", out)
        return out

    def test_every_file_passes_dciodvfy_and_reads_back_with_pydicom(self):
        for gantry in (0, 90, 33.5):
            g = self.geometry(gantry)
            pose = fx.pose_text(fx.POSE)
            fx.lfdrr("drr", "--ct", self.ct, "--geometry", g, "--pose", pose, "-o", self.name("d.dcm"))
            fx.lfdrr("drr", "--ct", self.ct, "--geometry", g, "--pose", pose, "-o", self.name("d.mha"))
            check = subprocess.run(["dciodvfy", self.name("d.dcm")], capture_output=True, text=True)
            report = check.stdout + check.stderr
            self.assertIn("RTImage", report)
            self.assertNotIn("Error", report, "gantry %g: %s" % (gantry, report))
            d = pydicom.dcmread(self.name("d.dcm"))
            geometry = json.load(open(g))
            self.assertEqual(d.SOPClassUID, RT_IMAGE_STORAGE)
            self.assertEqual(d.Modality, "RTIMAGE")
            self.assertEqual((d.Rows, d.Columns), (40, 48))
            self.assertAlmostEqual(float(d.GantryAngle), gantry, places=6)
            self.assertAlmostEqual(float(d.RadiationMachineSAD), 1000.0, places=6)
            self.assertAlmostEqual(float(d.RTImageSID), 1500.0, places=6)
            self.assertEqual([float(v) for v in d.ImagePlanePixelSpacing], [4.0, 5.0])  # row, then column
            self.assertEqual(d.RTImagePlane, "NORMAL")
            self.assertEqual(d.PixelIntensityRelationship, "LOG")
            self.assertEqual(d.PixelIntensityRelationshipSign, -1)
            self.assertEqual(d.PatientPosition, "HFS")
            iso = np.array(geometry["isocenter"])
            np.testing.assert_allclose([float(v) for v in d.IsocenterPosition], iso, atol=1e-6)
            # The first pixel's centre on the receptor: X_R = (cos g, sin g, 0), Y_R = (0, 0, 1) at the plane's
            # centre, SID from the source along the beam (PS3.3 C.8.8.2, IEC 61217).
            g_rad = math.radians(gantry)
            source = iso + 1000.0 * np.array([math.sin(g_rad), -math.cos(g_rad), 0.0])
            centre = source + 1500.0 * (iso - source) / 1000.0
            first = np.array(geometry["detector"]["origin"]) - centre
            xr = np.array([math.cos(g_rad), math.sin(g_rad), 0.0])
            np.testing.assert_allclose([float(v) for v in d.RTImagePosition], [first @ xr, first[2]], atol=1e-4)
            values = d.pixel_array.astype(np.float64) * float(d.RescaleSlope) + float(d.RescaleIntercept)
            drr = fx.read_mha(self.name("d.mha")).astype(np.float64)
            self.assertGreater(drr.max(), 1.0)
            self.assertLessEqual(np.abs(values - drr).max(), 0.5 * float(d.RescaleSlope) * (1 + 1e-6), gantry)

    def test_a_geometry_the_rt_image_cannot_express_is_refused(self):
        g = json.load(open(self.geometry(0)))
        c, s = math.cos(0.2), math.sin(0.2)
        g["detector"]["u"] = [c, 0.0, s]  # a detector tilted about the beam
        g["detector"]["v"] = [s, 0.0, -c]
        tilted = self.name("tilted.json")
        json.dump(g, open(tilted, "w"))
        run = subprocess.run([fx.LFDRR, "drr", "--ct", self.ct, "--geometry", tilted, "-o", self.name("t.dcm")],
                             capture_output=True, text=True)
        self.assertNotEqual(run.returncode, 0)
        self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
        self.assertIn("RT Image cannot express", run.stderr)
        self.assertFalse(os.path.exists(self.name("t.dcm")))


if __name__ == "__main__":
    unittest.main()
