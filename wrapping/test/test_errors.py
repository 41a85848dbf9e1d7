"""Bad input raises lightfielddrr.Error (a ValueError) with a message that names what is wrong."""
import os
import tempfile
import unittest

import numpy as np

import lightfielddrr as lf
import lfdrr_fixtures as fx


class ErrorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ct = lf.read_ct(fx.path("ct.mha"))
        cls.geometry = lf.Geometry.read(fx.path("geometry.json"))
        cls.slab = lf.Slab.read(fx.path("slab.nrrd"))
        cls.folder = tempfile.TemporaryDirectory()

    @classmethod
    def tearDownClass(cls):
        cls.folder.cleanup()

    def file(self, name, text):
        path = os.path.join(self.folder.name, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def assertError(self, text, function, *args, **kwargs):
        with self.assertRaises(lf.Error) as caught:
            function(*args, **kwargs)
        self.assertIn(text, str(caught.exception))
        self.assertNotIn("\n", str(caught.exception))

    def test_error_is_a_value_error(self):
        self.assertTrue(issubclass(lf.Error, ValueError))

    def test_bad_files(self):
        missing = os.path.join(self.folder.name, "missing.mha")
        self.assertError(missing + ": no such file", lf.read_ct, missing)
        text = self.file("notes.mha", "not an image\n")
        self.assertError(text + ":", lf.read_ct, text)
        self.assertError("no such radiograph file", lf.read_radiograph, missing)
        self.assertError("2-D", lf.read_ct, fx.path("drr_rc.mha"))
        self.assertError("bad.json", lf.Geometry.read, self.file("bad.json", "{ not json"))
        self.assertError("no such light slab file", lf.Slab.read, missing)
        self.assertError("slab.nrrd", lf.Slab.read, self.file("slab.nrrd", "NRRD0004\n"))
        self.assertError("geometry JSON", lf.Geometry.from_json, "{}")

    def test_a_slab_for_another_geometry(self):
        other = lf.Geometry.from_conventional(gantry=90, isocenter=self.ct, detector=fx.DETECTOR, spacing=4)
        self.assertError("another geometry", lf.Slab.read, fx.path("slab.nrrd"), other)
        self.assertError("another geometry", lf.drr, self.slab, other)

    def test_a_message_quoting_bytes_that_are_not_utf8_keeps_them(self):
        # A slab header whose geometry holds the byte 0xce: the JSON parser's message quotes it.
        path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "test", "fuzz", "corpus",
                            "lfdrrFuzzSlabReader", "ascii_bad_sample.nrrd")
        with self.assertRaises(lf.Error) as caught:
            lf.Slab.read(path)
        self.assertIn("ascii_bad_sample.nrrd: the light slab geometry is missing or invalid", str(caught.exception))
        self.assertIn("\\xce", str(caught.exception))

    def test_bad_ct_arrays(self):
        self.assertError("3-D", lf.CT, np.zeros((4, 4), dtype=np.float32))
        self.assertError("no voxels", lf.CT, np.zeros((0, 4, 4), dtype=np.float32))
        nan = np.zeros((4, 4, 4), dtype=np.float32)
        nan[1, 2, 3] = np.nan
        self.assertError("1 voxels are NaN", lf.CT, nan)
        self.assertError("spacing", lf.CT, np.zeros((4, 4, 4)), spacing=(0, 1, 1))
        self.assertError("spacing and origin", lf.CT, np.zeros((4, 4, 4)), spacing=(1, 1))
        # A NaN spacing or origin is refused before ITK's matrices see it (they abort the interpreter).
        self.assertError("spacing must be positive and finite", lf.CT, np.zeros((4, 4, 4)), spacing=(np.nan, 1, 1))
        self.assertError("origin must be finite", lf.CT, np.zeros((4, 4, 4)), origin=(0, np.inf, 0))
        self.assertError("orthonormal", lf.CT, np.zeros((4, 4, 4)), direction=[[1, 0, 0], [1, 0, 0], [0, 0, 1]])
        self.assertError("3x3", lf.CT, np.zeros((4, 4, 4)), direction=[[1, 0], [0, 1]])

    def test_bad_arguments(self):
        self.assertError("pose: expected 6 numbers", lf.drr, self.ct, self.geometry, (1, 2, 3, 4, 5))
        self.assertError("pose: the values must be finite", lf.drr, self.ct, self.geometry, (0, 0, 0, 0, 0, np.inf))
        self.assertError("thread count", lf.drr, self.ct, self.geometry, threads=0)
        self.assertError("mu_water", lf.drr, self.ct, self.geometry, mu_water=0)
        self.assertError("outside the light slab's range", lf.drr, self.slab, self.geometry, (6, 0, 0, 0, 0, 0))
        self.assertError("focal_size", lf.compute_slab, self.ct, self.geometry, focal_size=(1, 8))
        self.assertError("image_size: expected 2", lf.compute_slab, self.ct, self.geometry, image_size=(8,))
        self.assertError("range", lf.compute_slab, self.ct, self.geometry, range=(5, 5, 5, 5, 5, 95))
        self.assertError("detector", lf.Geometry.from_conventional, isocenter=(0, 0, 0), detector=(0, 4))
        self.assertError("spacing", lf.Geometry.from_conventional, isocenter=(0, 0, 0), spacing=-1)
        self.assertError("isocenter", lf.Geometry.from_conventional, isocenter=(0, 0))
        self.assertError("isocenter: expected a sequence of numbers", lf.Geometry.from_conventional, isocenter="c")
        self.assertError("spacing: expected a sequence of numbers", lf.Geometry.from_conventional,
                         isocenter=(0, 0, 0), spacing="0.8")
        self.assertError("SID", lf.Geometry.from_conventional, sad=1000, sid=500, isocenter=(0, 0, 0))
        self.assertError("gantry angle must be within [-360, 720]", lf.Geometry.from_conventional, gantry=1e20,
                         isocenter=(0, 0, 0))
        for plane in (-5, np.nan, 1e308):  # not replaced by the default without a word
            self.assertError("virtual image plane distance", lf.compute_slab, self.ct, self.geometry,
                             virtual_plane=plane)
        self.assertError("size", lf.phantom, size=4)
        with self.assertRaises(TypeError):
            lf.drr("ct.mha", self.geometry)

    def test_bad_registrations(self):
        xray = lf.drr(self.slab, self.geometry)
        self.assertError("or both", lf.register, xray, self.geometry)
        other = lf.phantom(size=40)
        self.assertError("slab: the light slab was computed from another CT", lf.register, xray, self.geometry,
                         ct=other, slab=self.slab)
        self.assertError("corrections", lf.register, xray, self.geometry, ct=self.ct, slab=self.slab,
                         corrections=21)
        self.assertError("shape is 64x63", lf.register, xray[:, :63], self.geometry, slab=self.slab)
        self.assertError("shape is 4096", lf.register, xray.ravel(), self.geometry, slab=self.slab)
        self.assertError("metric", lf.register, xray, self.geometry, slab=self.slab, metric="ncc")
        self.assertError("init", lf.register, xray, self.geometry, slab=self.slab, init=(0, 0, 0, 0, 0, 6))
        self.assertError("range", lf.register, xray, self.geometry, slab=self.slab, range=(0, 5, 5, 5, 5, 5))
        self.assertError("exceeds the light slab's range", lf.register, xray, self.geometry, slab=self.slab,
                         range=(6, 5, 5, 5, 5, 5))
        bad = xray.copy()
        bad[3, 4] = np.nan
        self.assertError("NaN", lf.register, bad, self.geometry, slab=self.slab)
        # What holds no pose: an all-zero radiograph, a mask of one pixel.
        self.assertError("a constant image holds no pose", lf.register, np.zeros_like(xray), self.geometry,
                         slab=self.slab)
        mask = np.zeros(xray.shape, dtype=np.uint8)
        mask[10, 10] = 1
        self.assertError("leave 1 pixels; at least 64", lf.register,
                         views=[{"radiograph": xray, "geometry": self.geometry, "slab": self.slab, "mask": mask}])


if __name__ == "__main__":
    unittest.main()
