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
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

import lightfielddrr as lf
import lfdrr_fixtures as fx

RT_IMAGE_STORAGE = "1.2.840.10008.5.1.4.1.1.481.1"


class InAFolder(unittest.TestCase):
    """A fresh folder per test, and the phantom CT the fixtures made."""

    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.ct = fx.path("ct.mha")

    def tearDown(self):
        self.folder.cleanup()

    def name(self, n):
        return os.path.join(self.folder.name, n)


class RTImageTest(InAFolder):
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

    def test_a_dicom_ct_gives_its_patient_study_and_frame_of_reference(self):
        # A small CT series written by pydicom: 24 axial slices of 32 x 32 (a water cylinder in air), HFS.
        folder = self.name("ct")
        os.makedirs(folder)
        patient, study, frame = "LFDRR-CT-7", generate_uid(), generate_uid()
        series = generate_uid()
        y, x = np.mgrid[0:32, 0:32]
        slab = np.where((x - 15.5) ** 2 + (y - 15.5) ** 2 < 12 ** 2, 0, -1000).astype(np.int16)
        for k in range(24):
            meta = FileMetaDataset()
            meta.MediaStorageSOPClassUID = "1.2.840.10008.5.1.4.1.1.2"
            meta.MediaStorageSOPInstanceUID = generate_uid()
            meta.TransferSyntaxUID = ExplicitVRLittleEndian
            d = FileDataset(None, {}, file_meta=meta, preamble=b"\0" * 128)
            d.SOPClassUID, d.SOPInstanceUID = meta.MediaStorageSOPClassUID, meta.MediaStorageSOPInstanceUID
            d.Modality, d.PatientName, d.PatientID, d.PatientSex = "CT", "Water^Cylinder", patient, "O"
            d.StudyInstanceUID, d.SeriesInstanceUID, d.FrameOfReferenceUID = study, series, frame
            d.StudyID, d.AccessionNumber, d.InstanceNumber = "S1", "A7", k + 1
            d.ImagePositionPatient = [-31.0, -31.0, -46.0 + 4.0 * k]
            d.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
            d.PixelSpacing, d.SliceThickness = [2.0, 2.0], 4.0
            d.Rows = d.Columns = 32
            d.SamplesPerPixel, d.PhotometricInterpretation = 1, "MONOCHROME2"
            d.BitsAllocated, d.BitsStored, d.HighBit, d.PixelRepresentation = 16, 16, 15, 1
            d.RescaleIntercept, d.RescaleSlope = 0, 1
            d.PixelData = slab.tobytes()
            d.save_as(os.path.join(folder, "slice%02d.dcm" % k), write_like_original=False)
        g = self.name("gct.json")
        fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", 90, "--detector", "40x32", "--spacing", 3,
                 "--ct", folder, "-o", g)
        fx.lfdrr("drr", "--ct", folder, "--geometry", g, "-o", self.name("ct.dcm"))
        check = subprocess.run(["dciodvfy", self.name("ct.dcm")], capture_output=True, text=True)
        self.assertNotIn("Error", check.stdout + check.stderr)
        d = pydicom.dcmread(self.name("ct.dcm"))
        self.assertEqual(d.PatientID, patient)
        self.assertEqual(str(d.PatientName), "Water^Cylinder")
        self.assertEqual(d.StudyInstanceUID, study)
        self.assertEqual(d.FrameOfReferenceUID, frame)
        self.assertEqual((d.StudyID, d.AccessionNumber), ("S1", "A7"))
        self.assertNotEqual(d.SeriesInstanceUID, series)  # a new series in the CT's study
        values = d.pixel_array * float(d.RescaleSlope) + float(d.RescaleIntercept)
        # Near the cylinder's axis (lateral view): its 48 mm diameter of water at 0.02 /mm, about 0.96.
        self.assertAlmostEqual(float(values[16, 20]), 0.96, delta=0.03)

    def test_round_trip_drr_to_rt_image_to_register(self):
        pose = (1.5, 2.0, -1.0, -1.0, 1.5, 2.5)
        args = []
        for gantry in (0, 90):
            dcm = self.name("v%d.dcm" % gantry)
            fx.lfdrr("drr", "--ct", self.ct, "--geometry", self.geometry(gantry, (96, 80), "3"), "--pose",
                     fx.pose_text(pose), "-o", dcm)
            args += ["--xray", dcm]
        out = self.name("r.json")
        fx.lfdrr("register", "--ct", self.ct, *args, "-o", out)
        result = json.load(open(out))
        self.assertEqual(result["radiograph_type"], "line-integral")
        np.testing.assert_allclose(result["pose"], pose, atol=0.05)
        # --geometry takes an RT Image: the same DRR as with the JSON geometry it was written from.
        fx.lfdrr("drr", "--ct", self.ct, "--geometry", self.name("v90.dcm"), "-o", self.name("a.mha"))
        fx.lfdrr("drr", "--ct", self.ct, "--geometry", self.name("g90.json"), "-o", self.name("b.mha"))
        self.assertEqual(fx.read_mha(self.name("a.mha")).tobytes(), fx.read_mha(self.name("b.mha")).tobytes())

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


def write_rt_image(path, values, gantry, iso, spacing=(4.0, 5.0), position=None, relationship="LOG", sign=-1,
                   **extra):
    """An RT Image written by pydicom alone: `values` (rows, columns) stored as 16 bits with rescale slope and
    intercept, the geometry in the RT Image module's tags (PS3.3 C.8.8.2)."""
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = RT_IMAGE_STORAGE
    meta.MediaStorageSOPInstanceUID = generate_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    d = FileDataset(path, {}, file_meta=meta, preamble=b"\0" * 128)
    d.SOPClassUID = RT_IMAGE_STORAGE
    d.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    d.Modality = "RTIMAGE"
    d.PatientName, d.PatientID = "Phantom", "LFDRR-1"
    d.StudyInstanceUID, d.SeriesInstanceUID = generate_uid(), generate_uid()
    rows, columns = values.shape
    d.Rows, d.Columns = rows, columns
    d.SamplesPerPixel, d.PhotometricInterpretation = 1, "MONOCHROME2"
    d.BitsAllocated, d.BitsStored, d.HighBit, d.PixelRepresentation = 16, 16, 15, 0
    low, high = float(values.min()), float(values.max())
    slope = (high - low) / 65535.0 if high > low else 1.0
    d.RescaleIntercept, d.RescaleSlope, d.RescaleType = "%.10g" % low, "%.10g" % slope, "US"
    stored = np.round((values - float(d.RescaleIntercept)) / float(d.RescaleSlope))
    d.PixelData = np.clip(stored, 0, 65535).astype("<u2").tobytes()
    d.PixelIntensityRelationship, d.PixelIntensityRelationshipSign = relationship, sign
    d.RTImageLabel, d.RTImagePlane, d.ImageType = "KV", "NORMAL", ["ORIGINAL", "PRIMARY", "DRR"]
    d.GantryAngle, d.RadiationMachineSAD, d.RTImageSID = gantry, 1000, 1500
    d.ImagePlanePixelSpacing = list(spacing)  # row, column
    if position is None:  # the first pixel's centre with the image centred on the beam
        position = (-0.5 * (columns - 1) * spacing[1], 0.5 * (rows - 1) * spacing[0])
    d.RTImagePosition = list(position)
    d.XRayImageReceptorAngle = 0
    d.IsocenterPosition = [float(v) for v in iso]
    d.PatientPosition = "HFS"
    for key, value in extra.items():
        if value is None:
            delattr(d, key)
        else:
            setattr(d, key, value)
    d.save_as(path, write_like_original=False)


class RTImageReadTest(InAFolder):
    """RT Images that pydicom wrote, at gantry 0, 90 and an oblique angle with a known pose, registered with no
    --geometry: as well as the same values as MetaImage with their JSON geometry."""

    def view(self, gantry, pose, intensity=False):
        g = self.name("g%g.json" % gantry)
        fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", gantry, "--detector", "48x40", "--spacing",
                 "5,4", "--ct", self.ct, "-o", g)
        fx.lfdrr("drr", "--ct", self.ct, "--geometry", g, "--pose", fx.pose_text(pose), "-o", self.name("p.mha"))
        values = fx.read_mha(self.name("p.mha")).astype(np.float64)
        iso = json.load(open(g))["isocenter"]
        dcm = self.name("x%g.dcm" % gantry)
        if intensity:
            write_rt_image(dcm, 4000.0 * np.exp(-values), gantry, iso, relationship="LIN", sign=1)
        else:
            write_rt_image(dcm, values, gantry, iso)
        return g, dcm

    def register(self, *args):
        out = self.name("r.json")
        fx.lfdrr("register", "--ct", self.ct, *args, "-o", out, statuses=(0, 4))  # one view: its depth is weak
        with open(out) as f:
            return json.load(f)

    def test_pydicom_rt_images_register_without_a_geometry(self):
        pose = (2.0, -1.5, 1.0, 1.5, -1.0, 2.0)
        views = [self.view(0, pose), self.view(90, pose), self.view(33.5, pose, intensity=True)]
        for g, dcm in views:
            fx.lfdrr("geometry", "--from-dicom", dcm, "-o", self.name("back.json"))
            a, b = json.load(open(g)), json.load(open(self.name("back.json")))
            np.testing.assert_allclose(b["source"], a["source"], atol=1e-6)
            np.testing.assert_allclose(b["detector"]["origin"], a["detector"]["origin"], atol=1e-6)
            np.testing.assert_allclose(b["detector"]["u"], a["detector"]["u"], atol=1e-9)
            np.testing.assert_allclose(b["detector"]["v"], a["detector"]["v"], atol=1e-9)
            self.assertEqual(b["detector"]["size"], [48, 40])
            np.testing.assert_allclose(b["detector"]["spacing"], [5.0, 4.0])
        # Two line-integral views (AP, lateral) as DICOM, then the same as MetaImage with JSON geometries.
        dicom = self.register("--xray", views[0][1], "--xray", views[1][1])
        self.assertEqual(dicom["radiograph_type"], "line-integral")
        fx.lfdrr("drr", "--ct", self.ct, "--geometry", views[0][0], "--pose", fx.pose_text(pose), "-o",
                 self.name("ap.mha"))
        fx.lfdrr("drr", "--ct", self.ct, "--geometry", views[1][0], "--pose", fx.pose_text(pose), "-o",
                 self.name("lat.mha"))
        meta = self.register("--xray", self.name("ap.mha"), "--geometry", views[0][0], "--xray", self.name("lat.mha"),
                             "--geometry", views[1][0])
        for result in (dicom, meta):
            np.testing.assert_allclose(result["pose"][:3], pose[:3], atol=0.05)
            np.testing.assert_allclose(result["pose"][3:], pose[3:], atol=0.05)
        np.testing.assert_allclose(dicom["pose"], meta["pose"], atol=0.01)
        # A DX image (no geometry in the file): with --geometry it registers as the RT Image does; without, one
        # line asks for it.
        dx = self.name("dx.dcm")
        write_rt_image(dx, fx.read_mha(self.name("ap.mha")).astype(np.float64), 0, [0, 0, 0],
                       SOPClassUID="1.2.840.10008.5.1.4.1.1.1.1", Modality="DX")
        with_geometry = self.register("--xray", dx, "--geometry", views[0][0], "--xray", views[1][1], "--geometry",
                                      views[1][0])
        np.testing.assert_allclose(with_geometry["pose"], meta["pose"], atol=0.01)
        run = subprocess.run([fx.LFDRR, "register", "--ct", self.ct, "--xray", dx, "-o", self.name("no.json")],
                             capture_output=True, text=True)
        self.assertNotEqual(run.returncode, 0)
        self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
        self.assertIn("give --geometry", run.stderr)
        # The oblique intensity image (LIN) alone, with the lateral: its type comes from the file.
        oblique = self.register("--xray", views[2][1])
        self.assertEqual(oblique["radiograph_type"], "intensity")
        np.testing.assert_allclose(oblique["pose"][:3], pose[:3], atol=0.5)

    def test_python_reads_the_xray_as_the_tool_does(self):
        pose = (2.0, -1.5, 1.0, 1.5, -1.0, 2.0)
        ct = lf.read_ct(self.ct)
        for gantry, intensity in ((0, False), (33.5, True)):
            g, dcm = self.view(gantry, pose, intensity=intensity)
            image, geometry, xray_type = lf.read_xray(dcm)
            self.assertEqual(xray_type, "intensity" if intensity else "line-integral")
            self.assertEqual(image.shape, (40, 48))
            fx.lfdrr("geometry", "--from-dicom", dcm, "-o", self.name("tool.json"))
            self.assertEqual(json.loads(geometry.to_json()), json.load(open(self.name("tool.json"))))
            tool = self.register("--xray", dcm)
            found = lf.register(radiograph=image, geometry=geometry, ct=ct, xray_type=xray_type, threads=fx.THREADS)
            np.testing.assert_allclose(found["pose"], tool["pose"], atol=1e-6)
        # An RT Image without an Isocenter Position: refused in one line naming it, registered with --isocenter
        # (isocenter= in Python) as the full file is.
        g, full = self.view(0, pose)
        iso = json.load(open(g))["isocenter"]
        bare = self.name("noiso.dcm")
        write_rt_image(bare, fx.read_mha(self.name("p.mha")).astype(np.float64), 0, iso, IsocenterPosition=None)
        self.assertFalse("IsocenterPosition" in pydicom.dcmread(bare))
        run = subprocess.run([fx.LFDRR, "register", "--ct", self.ct, "--xray", bare, "-o", self.name("no.json")],
                             capture_output=True, text=True)
        self.assertNotEqual(run.returncode, 0)
        self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
        self.assertIn("noiso.dcm: the RT Image has no Isocenter Position (300a,012c); give the isocenter", run.stderr)
        given = self.register("--xray", bare, "--isocenter", ",".join(repr(float(c)) for c in iso))
        whole = self.register("--xray", full)
        self.assertEqual(given["pose"], whole["pose"])
        with self.assertRaisesRegex(lf.Error, "noiso.dcm: the RT Image has no Isocenter Position"):
            lf.read_xray(bare)
        _, geometry, _ = lf.read_xray(bare, isocenter=iso)
        self.assertEqual(json.loads(geometry.to_json()), json.loads(lf.read_xray(full)[1].to_json()))
        # Other images need their geometry, and say nothing of their values.
        fx.lfdrr("drr", "--ct", self.ct, "--geometry", g, "-o", self.name("plain.mha"))
        with self.assertRaisesRegex(lf.Error, "plain.mha: not a DICOM RT Image, so it needs its projection"):
            lf.read_xray(self.name("plain.mha"))
        image, geometry, xray_type = lf.read_xray(self.name("plain.mha"), lf.Geometry.read(g))
        self.assertIsNone(xray_type)
        np.testing.assert_array_equal(image, lf.read_radiograph(self.name("plain.mha")))

    def test_patient_position_and_couch_angle_are_written_and_read_back(self):
        # pydicom reads the tags; dciodvfy accepts them; `geometry --from-dicom` gives the geometry back with them.
        for position, couch in (("FFS", 10.0), ("HFDL", -30.0), ("HFP", 0.0)):
            g = self.name("g.json")
            fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", 33.5, "--detector", "48x40", "--spacing",
                     "5,4", "--ct", self.ct, "--patient-position", position, "--couch", couch, "-o", g)
            fx.lfdrr("drr", "--ct", self.ct, "--geometry", g, "-o", self.name("d.dcm"))
            report = subprocess.run(["dciodvfy", self.name("d.dcm")], capture_output=True, text=True)
            self.assertNotIn("Error", report.stdout + report.stderr, position)
            d = pydicom.dcmread(self.name("d.dcm"))
            self.assertEqual(d.PatientPosition, position)
            self.assertEqual(float(d.PatientSupportAngle), couch)
            self.assertAlmostEqual(float(d.GantryAngle), 33.5, places=6)
            fx.lfdrr("geometry", "--from-dicom", self.name("d.dcm"), "-o", self.name("back.json"))
            with open(g) as a, open(self.name("back.json")) as b:
                written, back = json.load(a), json.load(b)
            self.assertEqual(back["patient_position"], position)
            self.assertEqual(back["couch_deg"], couch)
            np.testing.assert_allclose(back["source"], written["source"], atol=1e-6)
            for key in ("origin", "u", "v"):
                np.testing.assert_allclose(back["detector"][key], written["detector"][key], atol=1e-6)

    def test_bad_dicom_input_is_refused_in_one_line(self):
        g, dcm = self.view(0, (0, 0, 0, 0, 0, 0))
        values = fx.read_mha(self.name("p.mha")).astype(np.float64)
        iso = json.load(open(g))["isocenter"]
        cases = {
            "nosid.dcm": (dict(RTImageSID=None), "RT Image SID"),
            "nosad.dcm": (dict(RadiationMachineSAD=None), "Radiation Machine SAD"),
            "plane.dcm": (dict(RTImagePlane="NON_NORMAL"), "RT Image Plane"),
            "position.dcm": (dict(PatientPosition="HFX"), "'HFX' is not a patient position"),
            "frames.dcm": (dict(NumberOfFrames=3), "multi-frame"),
            "couch.dcm": (dict(PatientSupportAngle=1000), "Patient Support Angle"),
        }
        for file, (extra, message) in cases.items():
            write_rt_image(self.name(file), values, 0, iso, **extra)
        # A DICOM file that is no image: pydicom's dataset without Pixel Data.
        write_rt_image(self.name("noimage.dcm"), values, 0, iso, PixelData=None)
        cases["noimage.dcm"] = ({}, "holds no image")
        for file, (extra, message) in cases.items():
            out = self.name("out.json")
            run = subprocess.run([fx.LFDRR, "register", "--ct", self.ct, "--xray", self.name(file), "-o", out],
                                 capture_output=True, text=True)
            self.assertNotEqual(run.returncode, 0, file)
            self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
            self.assertIn(file, run.stderr)
            self.assertIn(message, run.stderr)
            self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
