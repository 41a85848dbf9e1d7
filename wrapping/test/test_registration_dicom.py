"""DICOM Spatial Registrations (REG) of a registration's answer, from Python (write_registration, read_registration)
and from `lfdrr register --reg-out`, checked by what nobody here wrote: pydicom reads the matrix, which must be
G(v)^-1 of the pose (docs/CONVENTIONS.md §2, written out below with NumPy) to 1e-6; dciodvfy (dicom3tools) reports
no error; the DICOM chest CT's frame, study and slices are the ones pydicom reads from its files."""
import json
import math
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np
import pydicom

import lightfielddrr as lf
import lfdrr_fixtures as fx

REG_STORAGE = "1.2.840.10008.5.1.4.1.1.66.1"
DATA = os.environ.get("LFDRR_DATA_DIR",
                      os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "data"))


def load(path):
    with open(path) as f:
        return json.load(f)


def motion(pose, c):
    """G(v) as a 4 x 4 matrix: p -> R (p - c) + c + t, R = Rz Ry Rx (degrees)."""
    x, y, z = (math.radians(a) for a in pose[3:])
    rx = np.array([[1, 0, 0], [0, math.cos(x), -math.sin(x)], [0, math.sin(x), math.cos(x)]])
    ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    rz = np.array([[math.cos(z), -math.sin(z), 0], [math.sin(z), math.cos(z), 0], [0, 0, 1]])
    r = rz @ ry @ rx
    g = np.eye(4)
    g[:3, :3] = r
    g[:3, 3] = np.asarray(c) + np.asarray(pose[:3]) - r @ np.asarray(c)
    return g


def matrix_of(item):
    """The matrix of a Registration Sequence item as pydicom reads it (row by row, PS3.3 C.20.2.1.1)."""
    matrices = item.MatrixRegistrationSequence[0].MatrixSequence
    assert len(matrices) == 1
    assert matrices[0].FrameOfReferenceTransformationMatrixType == "RIGID"
    return np.array([float(v) for v in matrices[0].FrameOfReferenceTransformationMatrix]).reshape(4, 4)


class RegistrationDICOMTest(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.ct = fx.path("ct.mha")

    def tearDown(self):
        self.folder.cleanup()

    def name(self, n):
        return os.path.join(self.folder.name, n)

    def check_dciodvfy(self, path):
        check = subprocess.run(["dciodvfy", path], capture_output=True, text=True)
        report = check.stdout + check.stderr
        self.assertIn("SpatialRegistration", report)
        self.assertNotIn("Error", report, report)

    def views(self, ct, pose, detector="40x32"):
        """AP and lateral geometries of `ct` and the radiographs at `pose` (the tool's)."""
        out = []
        for gantry in (0, 90):
            g, x = self.name("g%d.json" % gantry), self.name("x%d.mha" % gantry)
            fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", gantry, "--detector", detector,
                     "--spacing", 8, "--ct", ct, "-o", g)
            fx.lfdrr("drr", "--ct", ct, "--geometry", g, "--pose", fx.pose_text(pose), "-o", x)
            out.append((g, x))
        return out

    def test_the_matrix_is_the_inverse_of_the_pose_and_reads_back_as_it(self):
        views = self.views(self.ct, (2.0, -1.5, 1.0, 1.5, -1.0, 2.0))
        ct = lf.read_ct(self.ct)
        geometries = [lf.Geometry.read(g) for g, _ in views]
        result = lf.register(views=[{"radiograph": lf.read_radiograph(x), "geometry": geometry}
                                    for (_, x), geometry in zip(views, geometries)], ct=ct, threads=fx.THREADS)
        path = self.name("reg.dcm")
        frame = lf.write_registration(path, result, ct=self.ct, views=[g for g, _ in views])
        self.check_dciodvfy(path)
        d = pydicom.dcmread(path)
        self.assertEqual(d.SOPClassUID, REG_STORAGE)
        self.assertEqual(d.Modality, "REG")
        self.assertEqual(len(d.RegistrationSequence), 2)
        ct_item, moving = d.RegistrationSequence
        self.assertEqual(ct_item.FrameOfReferenceUID, d.FrameOfReferenceUID)
        np.testing.assert_array_equal(matrix_of(ct_item), np.eye(4))
        self.assertEqual(moving.FrameOfReferenceUID, frame)
        self.assertNotEqual(frame, d.FrameOfReferenceUID)
        self.assertIn(frame, d.ContentDescription)  # a new frame: the phantom's views name none
        iso = load(views[0][0])["isocenter"]
        found = motion(result["pose"], iso)
        m = matrix_of(moving)
        np.testing.assert_allclose(m, np.linalg.inv(found), atol=1e-6)
        np.testing.assert_allclose(m @ found, np.eye(4), atol=1e-6)
        # Read back: the same numbers and the pose, given the isocenter as a point or a Geometry.
        back = lf.read_registration(path, isocenter=geometries[0])
        np.testing.assert_allclose(back["pose"], result["pose"], atol=1e-6)
        np.testing.assert_allclose(lf.read_registration(path, isocenter=iso)["pose"], result["pose"], atol=1e-6)
        np.testing.assert_allclose(back["matrix"], m, atol=1e-12)
        self.assertEqual(back["frame_of_reference_uid"], d.FrameOfReferenceUID)
        self.assertEqual(back["moving_frame_of_reference_uid"], frame)
        self.assertEqual([r["matrix_type"] for r in back["registrations"]], ["RIGID", "RIGID"])
        self.assertNotIn("pose", lf.read_registration(path))
        # The tool registers the same views to the same bits, and its REG holds the same matrix.
        tool = self.name("tool.dcm")
        fx.lfdrr("register", "--ct", self.ct, "--xray", views[0][1], "--geometry", views[0][0], "--xray",
                 views[1][1], "--geometry", views[1][0], "--threads", fx.THREADS, "-o", self.name("r.json"),
                 "--reg-out", tool)
        self.assertEqual(load(self.name("r.json"))["pose"], list(result["pose"]))
        np.testing.assert_allclose(matrix_of(pydicom.dcmread(tool).RegistrationSequence[1]), m, atol=1e-12)
        # Six numbers do as the result; so does a Geometry as a view.
        again = self.name("again.dcm")
        lf.write_registration(again, result["pose"], views=[geometries[1]])
        np.testing.assert_allclose(matrix_of(pydicom.dcmread(again).RegistrationSequence[1]), m, atol=1e-12)

    def test_a_dicom_chest_gives_its_frame_study_patient_and_slices(self):
        chest = os.path.join(DATA, "chest_ct_dicom")
        if not os.path.isdir(chest):
            if os.environ.get("CI") == "true":
                self.fail("no test CT series at %s (set LFDRR_DATA_DIR)" % chest)
            self.skipTest("no test CT series at %s" % chest)
        folder = self.name("chest")
        os.makedirs(folder)
        names = ["00-slice%03d.dcm" % k for k in range(64, 76)]
        for n in names:
            shutil.copy(os.path.join(chest, n), folder)
        slices = [pydicom.dcmread(os.path.join(folder, n), stop_before_pixels=True) for n in names]
        g = self.name("g.json")
        fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", 0, "--detector", "40x32", "--spacing", 8,
                 "--ct", folder, "-o", g)
        pose = (1.0, -2.0, 0.5, -1.5, 2.0, 1.0)
        path = self.name("chest_reg.dcm")
        lf.write_registration(path, {"pose": pose}, ct=folder, views=[g], description="chest")
        self.check_dciodvfy(path)
        d = pydicom.dcmread(path)
        s = slices[0]
        self.assertEqual(d.FrameOfReferenceUID, s.FrameOfReferenceUID)
        self.assertEqual(d.RegistrationSequence[0].FrameOfReferenceUID, s.FrameOfReferenceUID)
        self.assertEqual(d.StudyInstanceUID, s.StudyInstanceUID)
        self.assertEqual(str(d.PatientName), str(s.PatientName))
        self.assertEqual(d.SeriesDescription, "chest")
        self.assertNotEqual(d.SeriesInstanceUID, s.SeriesInstanceUID)
        self.assertEqual(len(d.ReferencedSeriesSequence), 1)
        series = d.ReferencedSeriesSequence[0]
        self.assertEqual(series.SeriesInstanceUID, s.SeriesInstanceUID)
        self.assertEqual(sorted(i.ReferencedSOPInstanceUID for i in series.ReferencedInstanceSequence),
                         sorted(x.SOPInstanceUID for x in slices))
        self.assertEqual({i.ReferencedSOPClassUID for i in series.ReferencedInstanceSequence}, {s.SOPClassUID})
        self.assertEqual(sorted(i.ReferencedSOPInstanceUID for i in d.RegistrationSequence[0].ReferencedImageSequence),
                         sorted(x.SOPInstanceUID for x in slices))
        iso = load(g)["isocenter"]
        np.testing.assert_allclose(matrix_of(d.RegistrationSequence[1]), np.linalg.inv(motion(pose, iso)), atol=1e-6)
        np.testing.assert_allclose(lf.read_registration(path, isocenter=iso)["pose"], pose, atol=1e-6)

    def test_bad_input_is_refused_in_one_line_and_nothing_is_written(self):
        pose = (1, 2, 3, 1, 2, 3)
        g = lf.Geometry.from_conventional(sad=1000, sid=1500, gantry=0, isocenter=(0, 0, 0), detector=(8, 8),
                                          spacing=4)
        cases = [
            (self.name("no/such/reg.dcm"), "does not exist"),
            (self.name("reg.json"), "must end in one of .dcm"),
        ]
        for path, message in cases:
            with self.assertRaisesRegex(lf.Error, message):
                lf.write_registration(path, pose, views=[g])
        self.assertEqual(os.listdir(self.folder.name), [])
        with self.assertRaisesRegex(lf.Error, "give views .* or isocenter="):
            lf.write_registration(self.name("r.dcm"), pose)
        with self.assertRaisesRegex(lf.Error, r"views\[0\]: a view is a path"):
            lf.write_registration(self.name("r.dcm"), pose, views=[3])
        with self.assertRaisesRegex(lf.Error, "result\\['pose'\\]"):
            lf.write_registration(self.name("r.dcm"), (1, 2, 3), views=[g])
        self.assertEqual(os.listdir(self.folder.name), [])
        # A file that is no REG: named, with the tag.
        rt = self.name("rt.dcm")
        fx.lfdrr("drr", "--ct", self.ct, "--geometry", fx.path("geometry.json"), "-o", rt)
        with self.assertRaisesRegex(lf.Error, r"rt.dcm: SOP Class UID \(0008,0016\) is '1.2.840.10008.5.1.4.1.1.481.1'"):
            lf.read_registration(rt)
        with self.assertRaisesRegex(lf.Error, "ct.mha: not a DICOM file"):
            lf.read_registration(self.ct)


if __name__ == "__main__":
    unittest.main()
