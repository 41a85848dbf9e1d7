"""Damaged DICOM files raise lightfielddrr.Error with one line naming the file, and the interpreter lives on (GDCM's
assertions used to end it): cut files, Pixel Data of the wrong length, a colour image, two frames, a slope of 0,
NaN or inf, a size claimed far beyond the data, a series folder with one slice cut. MONOCHROME1 reads as the
same values as MONOCHROME2 (the Modality LUT's values: the photometric interpretation is how a display shows
them)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import pydicom
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, ImplicitVRLittleEndian, generate_uid

import lightfielddrr as lf
import lfdrr_fixtures as fx

CT_IMAGE_STORAGE = "1.2.840.10008.5.1.4.1.1.2"


def ct_slice(path, z, rows=6, columns=8, implicit=True, series="1.2.826.0.1.3680043.2.1125.5", **changes):
    """A small CT slice written with pydicom; `changes` set or replace elements after the defaults."""
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = CT_IMAGE_STORAGE
    meta.MediaStorageSOPInstanceUID = generate_uid()
    meta.TransferSyntaxUID = ImplicitVRLittleEndian if implicit else ExplicitVRLittleEndian
    ds = FileDataset(path, {}, file_meta=meta, preamble=b"\0" * 128)
    ds.is_little_endian = True
    ds.is_implicit_VR = implicit
    ds.SOPClassUID = CT_IMAGE_STORAGE
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.Modality = "CT"
    ds.StudyInstanceUID = "1.2.826.0.1.3680043.2.1125.4"
    ds.SeriesInstanceUID = series
    ds.InstanceNumber = int(z) + 1
    ds.ImagePositionPatient = [0, 0, z]
    ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
    ds.PixelSpacing = [1, 1]
    ds.SliceThickness = 1
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.Rows = rows
    ds.Columns = columns
    ds.BitsAllocated = 16
    ds.BitsStored = 12
    ds.HighBit = 11
    ds.PixelRepresentation = 0
    ds.RescaleIntercept = "-1024"
    ds.RescaleSlope = "1"
    ds.PixelData = (np.arange(rows * columns, dtype=np.uint16) * 37 % 4096).astype("<u2").tobytes()
    for key, value in changes.items():
        setattr(ds, key, value)
    ds.save_as(path, write_like_original=False)
    return path


class HostileDICOMTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.TemporaryDirectory()
        cls.good = os.path.join(cls.folder.name, "good.dcm")
        fx.lfdrr("drr", "--ct", fx.path("ct.mha"), "--geometry", fx.path("geometry.json"), "-o", cls.good)
        with open(cls.good, "rb") as f:
            cls.bytes = f.read()

    @classmethod
    def tearDownClass(cls):
        cls.folder.cleanup()

    def name(self, n):
        return os.path.join(self.folder.name, n)

    def write(self, n, data):
        with open(self.name(n), "wb") as f:
            f.write(data)
        return self.name(n)

    def assertRefused(self, path, problem, function, *args):
        with self.assertRaises(lf.Error) as caught:
            function(path, *args)
        message = str(caught.exception)
        self.assertTrue(message.startswith(path + ":"), message)
        self.assertIn(problem, message)
        self.assertNotIn("\n", message)

    def test_cut_files_raise_in_every_reader(self):
        pixels = pydicom.dcmread(self.good).PixelData
        cuts = {132: "is cut", 200: "(cut?)", 400: "(cut?)", len(self.bytes) - len(pixels) // 2: "Pixel Data (7fe0,0010)"}
        for length, problem in cuts.items():
            path = self.write("cut%d.dcm" % length, self.bytes[:length])
            for reader in (lf.read_xray, lf.read_radiograph, lf.read_ct):
                self.assertRefused(path, problem, reader)
        # The interpreter lives on and reads the good file.
        image, geometry, kind = lf.read_xray(self.good)[:3]
        self.assertEqual(kind, "line-integral")

    def test_a_damaged_file_does_not_end_a_fresh_interpreter(self):
        path = self.write("cut200_child.dcm", self.bytes[:200])
        script = ("import lightfielddrr as lf\n"
                  "for r in (lf.read_xray, lf.read_radiograph, lf.read_ct):\n"
                  "    try:\n        r(%r)\n    except lf.Error as e:\n        print('refused')\n"
                  "print('alive')\n" % path)
        run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertEqual(run.stdout.split(), ["refused"] * 3 + ["alive"])
        self.assertEqual(run.stderr, "")

    def test_images_that_are_not_what_they_claim(self):
        cases = {
            "short.dcm": ({"PixelData": b"\0" * 90}, "Pixel Data (7fe0,0010) holds 90 bytes"),
            "long.dcm": ({"PixelData": b"\0" * 100}, "Pixel Data (7fe0,0010) holds 100 bytes"),
            "rgb.dcm": ({"SamplesPerPixel": 3, "PhotometricInterpretation": "RGB", "PlanarConfiguration": 0,
                         "PixelData": b"\0" * 288}, "Samples per Pixel (0028,0002) is 3"),
            "frames.dcm": ({"NumberOfFrames": 2, "PixelData": b"\0" * 192}, "multi-frame"),
            "slope0.dcm": ({"RescaleSlope": "0"}, "Rescale Slope (0028,1053) is '0'"),
            "slopenan.dcm": ({"RescaleSlope": "NaN"}, "Rescale Slope (0028,1053)"),
            "slopeinf.dcm": ({"RescaleSlope": "inf"}, "Rescale Slope (0028,1053)"),
            "huge.dcm": ({"Rows": 16384, "Columns": 16384}, "16384 x 16384 x 1 x 2 = 536870912 bytes"),
        }
        for n, (changes, problem) in cases.items():
            for implicit in (True, False):
                path = ct_slice(self.name(("i_" if implicit else "e_") + n), 0.0, implicit=implicit, **changes)
                for reader in (lf.read_radiograph, lf.read_ct):
                    self.assertRefused(path, problem, reader)

    def test_monochrome1_reads_as_monochrome2(self):
        two = ct_slice(self.name("mono2.dcm"), 0.0)
        one = ct_slice(self.name("mono1.dcm"), 0.0, PhotometricInterpretation="MONOCHROME1")
        a, b = lf.read_radiograph(two), lf.read_radiograph(one)
        stored = pydicom.dcmread(two).pixel_array.astype(np.float64) - 1024.0
        np.testing.assert_array_equal(a, stored)
        np.testing.assert_array_equal(b, stored)
        d = pydicom.dcmread(self.good)
        d.PhotometricInterpretation = "MONOCHROME1"
        d.save_as(self.name("rt_mono1.dcm"))
        x2, x1 = lf.read_xray(self.good)[0], lf.read_xray(self.name("rt_mono1.dcm"))[0]
        np.testing.assert_array_equal(x1, x2)
        # A CT series: the same voxels whichever interpretation its slices carry.
        volumes = []
        for mono in ("MONOCHROME2", "MONOCHROME1"):
            series = self.name("series_" + mono)
            os.mkdir(series)
            for k in range(3):
                ct_slice(os.path.join(series, "s%d.dcm" % k), float(k), PhotometricInterpretation=mono)
            volumes.append(lf.read_ct(series).array)
        np.testing.assert_array_equal(volumes[0], volumes[1])
        np.testing.assert_array_equal(volumes[0][1], stored)

    def test_a_series_with_one_slice_cut(self):
        series = self.name("series")
        os.mkdir(series)
        paths = [ct_slice(os.path.join(series, "s%d.dcm" % k), float(k)) for k in range(4)]
        ct = lf.read_ct(series)
        self.assertEqual(ct.array.shape, (4, 6, 8))
        with open(paths[2], "rb") as f:
            data = f.read()
        with open(paths[2], "wb") as f:
            f.write(data[:-48])  # half of its pixels
        with self.assertRaises(lf.Error) as caught:
            lf.read_ct(series)
        message = str(caught.exception)
        self.assertIn(paths[2] + ": Pixel Data (7fe0,0010) is 96 bytes long but the file holds only 48", message)
        self.assertNotIn("\n", message)

    def test_a_series_file_without_pixels_but_with_samples_per_pixel_above_4(self):
        # GDCM's series scanner reads the image attributes of every file of the folder, pixels or none, and aborts on
        # Samples per Pixel above 4 (found by the DICOM fuzzer): refused in one line instead, the interpreter alive.
        series = self.name("series_spp")
        os.mkdir(series)
        for k in range(3):
            ct_slice(os.path.join(series, "s%d.dcm" % k), float(k))
        odd = ct_slice(os.path.join(series, "t.dcm"), 3.0, SamplesPerPixel=7)
        ds = pydicom.dcmread(odd)
        del ds.PixelData
        ds.save_as(odd, write_like_original=False)
        with self.assertRaises(lf.Error) as caught:
            lf.read_ct(series)
        message = str(caught.exception)
        self.assertIn(odd + ": Samples per Pixel (0028,0002) is 7", message)
        self.assertNotIn("\n", message)

    def test_radiographs_of_another_patient_are_refused_unless_allowed(self):
        # A small CT series of patient P-001; its DRR as an RT Image carries the patient; the same RT Image with
        # another Patient ID is refused by lfdrr register (one line naming the file and the tag, nothing written),
        # registered with --allow-other-patient, and RESULT.json records both files' frames.
        series = self.name("ct_series")
        os.makedirs(series, exist_ok=True)
        for z in range(24):
            ct_slice(os.path.join(series, "s%02d.dcm" % z), z, rows=24, columns=24, PatientID="P-001",
                     PatientName="DOE^JOHN", FrameOfReferenceUID="1.2.826.0.1.3680043.2.1125.7")
        geometry = self.name("g_series.json")
        fx.lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", 0, "--detector", "24x24", "--spacing", 1,
                 "--ct", series, "-o", geometry)
        mine = self.name("mine.dcm")
        fx.lfdrr("drr", "--ct", series, "--geometry", geometry, "--pose", "1,0,0,0,0,0", "-o", mine)
        self.assertEqual(pydicom.dcmread(mine).PatientID, "P-001")
        other = self.name("other.dcm")
        ds = pydicom.dcmread(mine)
        ds.PatientID = "P-002"
        ds.save_as(other)
        result = self.name("other.json")
        run = subprocess.run([fx.LFDRR, "register", "--xray", other, "--ct", series, "--metric", "cc", "-o", result],
                             capture_output=True, text=True)
        self.assertEqual(run.returncode, 1, run.stderr)
        self.assertEqual(run.stderr.count("\n"), 1, run.stderr)
        self.assertIn(other + ": Patient ID (0010,0020) is 'P-002' but " + series + "'s is 'P-001'", run.stderr)
        self.assertIn("--allow-other-patient", run.stderr)
        self.assertFalse(os.path.exists(result))
        # Allowed: registered, and said so in the result with both frames.
        fx.lfdrr("register", "--xray", other, "--ct", series, "--metric", "cc", "--allow-other-patient", "-o", result,
                 statuses=(0, 3, 4))
        with open(result) as f:
            answer = json.load(f)
        self.assertTrue(answer["other_patient_allowed"])
        self.assertEqual(answer["ct_dicom"]["patient_id"], "P-001")
        self.assertEqual(answer["ct_dicom"]["frame_of_reference_uid"], "1.2.826.0.1.3680043.2.1125.7")
        self.assertEqual(answer["views"][0]["dicom"]["patient_id"], "P-002")
        self.assertEqual(answer["views"][0]["dicom"]["sop_instance_uid"], ds.SOPInstanceUID)
        # The patient's own RT Image needs no option.
        fx.lfdrr("register", "--xray", mine, "--ct", series, "--metric", "cc", "-o", self.name("mine.json"),
                 statuses=(0, 3, 4))
        with open(self.name("mine.json")) as f:
            self.assertFalse(json.load(f)["other_patient_allowed"])


if __name__ == "__main__":
    unittest.main()
