"""DICOM RT Structure Sets read by read_structures and read_structure_box: files written with pydicom (accepted by
dciodvfy, dicom3tools) with known contours, whose box must be the contours' bounds widened by the margin exactly;
bad files and arguments refused in one line naming the file and the tag or the name; `lfdrr drr --structure
FILE:NAME --margin MM` renders what `--ct-box` of that box renders."""
import os
import subprocess
import tempfile
import unittest

import numpy as np

import pydicom
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.sequence import Sequence
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

import lightfielddrr as lf
import lfdrr_fixtures as fx

RTSTRUCT_STORAGE = "1.2.840.10008.5.1.4.1.1.481.3"
DATA = os.environ.get("LFDRR_DATA_DIR",
                      os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "data"))

# The structures written: name -> contours (each a list of (x, y, z) in mm). Values exact in binary and in DS.
STRUCTURES = {
    "BODY": [[(-200.0, -150.0, -40.0), (200.0, -150.0, -40.0), (0.0, 150.0, -40.0)]],
    "SPINE": [[(-20.0, 40.0, -30.0), (15.5, 40.0, -30.0), (0.0, 75.25, -30.0)],
              [(-5.0, 45.0, 12.5), (5.0, 50.0, 12.5), (0.0, 60.0, 12.5), (-2.0, 58.0, 12.5)]],
}


def write_structure_set(path, frame, structures=STRUCTURES, empty=()):
    """An RT Structure Set of the structures (their contours) and of the names in `empty` (no contours), all of
    the Frame of Reference `frame`."""
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = RTSTRUCT_STORAGE
    meta.MediaStorageSOPInstanceUID = generate_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID = RTSTRUCT_STORAGE
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.PatientName = "Test^Structures"
    ds.PatientID = "LFDRR-RTSS"
    ds.PatientBirthDate = ""
    ds.PatientSex = ""
    ds.StudyInstanceUID = generate_uid()
    ds.StudyDate = "20260101"
    ds.StudyTime = "120000"
    ds.ReferringPhysicianName = ""
    ds.StudyID = "1"
    ds.AccessionNumber = ""
    ds.Modality = "RTSTRUCT"
    ds.SeriesInstanceUID = generate_uid()
    ds.SeriesNumber = 1
    ds.OperatorsName = ""
    ds.Manufacturer = "LightFieldDRR tests"
    ds.FrameOfReferenceUID = frame
    ds.PositionReferenceIndicator = ""
    ds.StructureSetLabel = "TEST"
    ds.StructureSetDate = "20260101"
    ds.StructureSetTime = "120000"
    reference = Dataset()
    reference.FrameOfReferenceUID = frame
    ds.ReferencedFrameOfReferenceSequence = Sequence([reference])
    rois, contours, observations = [], [], []
    names = list(structures) + list(empty)
    for number, name in enumerate(names, start=1):
        roi = Dataset()
        roi.ROINumber = number
        roi.ReferencedFrameOfReferenceUID = frame
        roi.ROIName = name
        roi.ROIGenerationAlgorithm = "MANUAL"
        rois.append(roi)
        observation = Dataset()
        observation.ObservationNumber = number
        observation.ReferencedROINumber = number
        observation.RTROIInterpretedType = "ORGAN"
        observation.ROIInterpreter = ""
        observations.append(observation)
        if name not in structures:
            continue
        item = Dataset()
        item.ReferencedROINumber = number
        item.ROIDisplayColor = [255, 0, 0]
        sequence = []
        for k, points in enumerate(structures[name], start=1):
            contour = Dataset()
            contour.ContourNumber = k
            contour.ContourGeometricType = "CLOSED_PLANAR"
            contour.NumberOfContourPoints = len(points)
            contour.ContourData = [v for p in points for v in p]
            sequence.append(contour)
        item.ContourSequence = Sequence(sequence)
        contours.append(item)
    ds.StructureSetROISequence = Sequence(rois)
    ds.ROIContourSequence = Sequence(contours)
    ds.RTROIObservationsSequence = Sequence(observations)
    ds.save_as(path, write_like_original=False)


def bounds(contours, margin):
    points = [p for c in contours for p in c]
    return tuple(min(p[i] for p in points) - margin for i in range(3)) + \
        tuple(max(p[i] for p in points) + margin for i in range(3))


class StructureSetTest(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.frame = generate_uid()
        self.path = self.name("rtss.dcm")
        write_structure_set(self.path, self.frame, empty=("EMPTY",))

    def tearDown(self):
        self.folder.cleanup()

    def name(self, n):
        return os.path.join(self.folder.name, n)

    def refused(self, problem, f, *args, **kwargs):
        with self.assertRaises(lf.Error) as c:
            f(*args, **kwargs)
        message = str(c.exception)
        self.assertNotIn("\n", message)
        self.assertIn(problem, message)
        return message

    def test_dciodvfy_accepts_the_test_file(self):
        check = subprocess.run(["dciodvfy", self.path], capture_output=True, text=True)
        report = check.stdout + check.stderr
        self.assertIn("RTStructureSet", report)
        self.assertNotIn("Error", report, report)

    def test_names_numbers_and_frames_as_pydicom_reads_them(self):
        d = pydicom.dcmread(self.path)
        read = lf.read_structures(self.path)
        self.assertEqual([r["name"] for r in read], [r.ROIName for r in d.StructureSetROISequence])
        self.assertEqual([r["number"] for r in read], [int(r.ROINumber) for r in d.StructureSetROISequence])
        self.assertEqual({r["frame_of_reference_uid"] for r in read}, {self.frame})

    def test_the_box_is_the_contours_bounds_and_the_margin_exactly(self):
        for name in STRUCTURES:
            for margin in (0.0, 2.5, 10.0):
                self.assertEqual(lf.read_structure_box(self.path, name, margin), bounds(STRUCTURES[name], margin))
        self.assertEqual(lf.read_structure_box(self.path, "SPINE"), bounds(STRUCTURES["SPINE"], 10.0))

    def test_refusals_name_the_file_and_the_tag_or_name(self):
        m = self.refused("no structure named 'LIVER'", lf.read_structure_box, self.path, "LIVER", 10.0)
        self.assertTrue(m.startswith(self.path + ":"), m)
        self.assertIn("it has 'BODY', 'SPINE', 'EMPTY'", m)
        self.refused("structure 'EMPTY' (ROI Number 3) has no item in the ROI Contour Sequence (3006,0039)",
                     lf.read_structure_box, self.path, "EMPTY", 10.0)
        for margin in (-0.5, float("nan"), float("inf")):
            self.refused("not a margin", lf.read_structure_box, self.path, "SPINE", margin)
        # Not an RT Structure Set: the same data set with the SOP Class of a CT image.
        d = pydicom.dcmread(self.path)
        d.SOPClassUID = "1.2.840.10008.5.1.4.1.1.2"
        d.file_meta.MediaStorageSOPClassUID = d.SOPClassUID
        ct = self.name("ct_class.dcm")
        d.save_as(ct, write_like_original=False)
        self.refused("SOP Class UID (0008,0016) is '1.2.840.10008.5.1.4.1.1.2', not RT Structure Set Storage",
                     lf.read_structures, ct)
        # Contour Data of pairs, not triplets.
        d = pydicom.dcmread(self.path)
        d.ROIContourSequence[1].ContourSequence[0].ContourData = [1.0, 2.0, 3.0, 4.0]
        pairs = self.name("pairs.dcm")
        d.save_as(pairs, write_like_original=False)
        self.refused("Contour Data (3006,0050) of item 1 of its Contour Sequence (3006,0040) holds 4 numbers",
                     lf.read_structure_box, pairs, "SPINE", 10.0)
        self.refused("no such DICOM file", lf.read_structures, self.name("missing.dcm"))
        # A Structure Set ROI Sequence item without its ROI Number.
        d = pydicom.dcmread(self.path)
        del d.StructureSetROISequence[0].ROINumber
        nonumber = self.name("nonumber.dcm")
        d.save_as(nonumber, write_like_original=False)
        self.refused("item 1 of the Structure Set ROI Sequence (3006,0020): ROI Number (3006,0022) is ''",
                     lf.read_structures, nonumber)

    @unittest.skipUnless(os.path.isdir(os.path.join(DATA, "chest_ct_dicom")), "the DICOM chest CT is not there")
    def test_the_frame_of_reference_must_be_the_cts(self):
        folder = os.path.join(DATA, "chest_ct_dicom")
        first = sorted(f for f in os.listdir(folder) if f.endswith(".dcm"))[0]
        chest = pydicom.dcmread(os.path.join(folder, first), stop_before_pixels=True).FrameOfReferenceUID
        same = self.name("same.dcm")
        write_structure_set(same, chest)
        self.assertEqual(lf.read_structure_box(same, "SPINE", 5.0, ct=folder), bounds(STRUCTURES["SPINE"], 5.0))
        m = self.refused("not the CT's '%s'" % chest, lf.read_structure_box, self.path, "SPINE", 5.0, ct=folder)
        self.assertTrue(m.startswith(self.path + ":"), m)
        self.assertIn(self.frame, m)


class StructureOptionTest(unittest.TestCase):
    """lfdrr drr, slab and register --structure RTSTRUCT.dcm:NAME --margin MM: the --ct-box of the structure's box."""

    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.rtss = os.path.join(self.folder.name, "rtss.dcm")
        write_structure_set(self.rtss, generate_uid())
        self.ct, self.geometry = fx.path("ct.mha"), fx.path("geometry.json")

    def tearDown(self):
        self.folder.cleanup()

    def drr(self, out, *region):
        return subprocess.run([fx.LFDRR, "drr", "--ct", self.ct, "--geometry", self.geometry, "--box-mode", "inside",
                               "-o", out] + [str(a) for a in region], capture_output=True, text=True)

    def test_the_structure_renders_as_its_box(self):
        box = lf.read_structure_box(self.rtss, "SPINE", 5.0)
        a, b = os.path.join(self.folder.name, "a.mha"), os.path.join(self.folder.name, "b.mha")
        self.assertEqual(self.drr(a, "--structure", self.rtss + ":SPINE", "--margin", 5).returncode, 0)
        self.assertEqual(self.drr(b, "--ct-box", ",".join(repr(v) for v in box)).returncode, 0)
        np.testing.assert_array_equal(fx.read_mha(a), fx.read_mha(b))
        self.assertGreater(float(fx.read_mha(a).max()), 0.0)  # the box holds part of the phantom
        # The default margin is 10 mm.
        c = os.path.join(self.folder.name, "c.mha")
        self.assertEqual(self.drr(c, "--structure", self.rtss + ":SPINE").returncode, 0)
        d = os.path.join(self.folder.name, "d.mha")
        box10 = lf.read_structure_box(self.rtss, "SPINE")
        self.assertEqual(self.drr(d, "--ct-box", ",".join(repr(v) for v in box10)).returncode, 0)
        np.testing.assert_array_equal(fx.read_mha(c), fx.read_mha(d))

    def test_refusals_are_one_line_and_write_nothing(self):
        out = os.path.join(self.folder.name, "out.mha")
        cases = [(["--structure", self.rtss + ":LIVER"], "no structure named 'LIVER'"),
                 (["--structure", self.rtss + ":SPINE", "--margin", -1], "not a margin"),
                 (["--structure", self.rtss + ":SPINE", "--ct-box", "0,0,0,1,1,1"], "--structure"),
                 (["--margin", 5], "--margin"),
                 (["--structure", self.rtss], "--structure")]
        for args, problem in cases:
            run = self.drr(out, *args)
            self.assertNotEqual(run.returncode, 0, args)
            self.assertIn(problem, run.stderr, args)
            self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
            self.assertFalse(os.path.exists(out), args)
        for command in (["slab", "--ct", self.ct, "--geometry", self.geometry, "-o",
                         os.path.join(self.folder.name, "s.nrrd")],
                        ["register", "--slab", fx.path("slab.nrrd"), "--geometry", self.geometry, "--xray",
                         fx.path("drr_rc.mha"), "-o", os.path.join(self.folder.name, "r.json")]):
            run = subprocess.run([fx.LFDRR] + command + ["--structure", self.rtss + ":LIVER"], capture_output=True,
                                 text=True)
            self.assertNotEqual(run.returncode, 0, command)
            self.assertIn("no structure named 'LIVER'", run.stderr, command)


if __name__ == "__main__":
    unittest.main()
