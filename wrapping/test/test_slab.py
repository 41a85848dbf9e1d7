"""Light slabs from Python: computed as the lfdrr tool computes them, saved and loaded, viewed without copies."""
import gc
import json
import os
import tempfile
import unittest

import numpy as np

import lightfielddrr as lf
import lfdrr_fixtures as fx


class SlabTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ct = lf.read_ct(fx.path("ct.mha"))
        cls.geometry = lf.Geometry.read(fx.path("geometry.json"))
        cls.slab = lf.compute_slab(cls.ct, cls.geometry, focal_size=fx.FOCAL_SIZE, image_size=fx.IMAGE_SIZE,
                                   threads=fx.THREADS)

    def test_computed_slab_equals_the_tools_file(self):
        samples = self.slab.samples
        nu, nv = fx.FOCAL_SIZE
        ns, nt = fx.IMAGE_SIZE
        self.assertEqual(self.slab.size, (nu, nv, ns, nt))
        self.assertEqual(samples.shape, (nv, nu, nt, ns))
        self.assertEqual(samples.dtype, np.float32)
        self.assertEqual(self.slab.nbytes, samples.nbytes)
        self.assertEqual(self.slab.range, (5.0,) * 6)
        cli = fx.read_nrrd(fx.path("slab.nrrd"))
        self.assertEqual(cli.shape, samples.shape)
        self.assertGreater(float(samples.max()), 1.0)
        self.assertEqual(samples.tobytes(), cli.tobytes())
        self.assertEqual(self.slab.geometry_json, lf.Slab.read(fx.path("slab.nrrd")).geometry_json)

    def test_save_and_load(self):
        with tempfile.TemporaryDirectory() as folder:
            name = os.path.join(folder, "slab.nrrd")
            self.slab.write(name)
            self.assertEqual(os.listdir(folder), ["slab.nrrd"])
            loaded = lf.Slab.read(name, self.geometry)
            self.assertEqual(loaded.samples.tobytes(), self.slab.samples.tobytes())
            self.assertEqual(fx.read_nrrd(name).tobytes(), self.slab.samples.tobytes())
        self.assertEqual(loaded.geometry_json, self.slab.geometry_json)
        self.assertEqual(loaded.size, self.slab.size)
        self.assertEqual(loaded.range, self.slab.range)
        self.assertIn("focal plane", loaded.describe().lower())

    def test_samples_are_a_view(self):
        a = self.slab.samples
        b = self.slab.samples
        self.assertEqual(a.__array_interface__["data"][0], b.__array_interface__["data"][0])
        self.assertFalse(a.flags.writeable)
        self.assertTrue(a.flags.c_contiguous)
        slab = lf.Slab.read(fx.path("slab.nrrd"))
        view = slab.samples
        self.assertIs(view.base, slab)
        expected = view.copy()
        del slab
        gc.collect()
        junk = [np.full(view.size, -3.0, dtype=np.float32) for _ in range(4)]
        self.assertTrue(np.array_equal(view, expected))
        del junk

    @staticmethod
    def mappings_of(path):
        """The address ranges /proc/self/maps lists for a file (Linux)."""
        real = os.path.realpath(path)
        with open("/proc/self/maps") as maps:
            return [tuple(int(a, 16) for a in line.split()[0].split("-"))
                    for line in maps if line.rstrip().endswith(real)]

    @unittest.skipUnless(os.path.exists("/proc/self/maps"), "needs Linux's /proc/self/maps")
    def test_read_maps_the_file_read_only(self):
        with tempfile.TemporaryDirectory() as folder:
            name = os.path.join(folder, "mapped.nrrd")
            self.slab.write(name)
            self.assertEqual(self.mappings_of(name), [])
            slab = lf.Slab.read(name)
            view = slab.samples
            address = view.__array_interface__["data"][0]
            # The samples are the file's pages: the view's address lies in the file's mapping, no copy.
            ranges = self.mappings_of(name)
            self.assertTrue(any(lo <= address and address + view.nbytes <= hi for lo, hi in ranges), ranges)
            self.assertEqual(address % 64, 0)
            self.assertFalse(view.flags.writeable)
            with self.assertRaises(ValueError):
                view.setflags(write=True)
            self.assertEqual(view.tobytes(), self.slab.samples.tobytes())
            del slab, view
            gc.collect()
            self.assertEqual(self.mappings_of(name), [], "the mapping outlived the slab and its views")

    def test_slab_options(self):
        raw = lf.compute_slab(self.ct, self.geometry, range=(2, 2, 2, 1, 1, 1), focal_size=(4, 3),
                              image_size=(16, 12), raw=True, threads=1)
        self.assertEqual(raw.size, (4, 3, 16, 12))
        self.assertEqual(raw.samples.shape, (3, 4, 12, 16))
        self.assertEqual(raw.range, (2.0, 2.0, 2.0, 1.0, 1.0, 1.0))
        # Sums of HU (above the threshold 0) rather than of attenuations of about 0.02 /mm.
        mu = lf.compute_slab(self.ct, self.geometry, range=(2, 2, 2, 1, 1, 1), focal_size=(4, 3),
                             image_size=(16, 12), threads=1)
        self.assertFalse(json.loads(raw.geometry_json)["hu_to_attenuation"])
        self.assertTrue(json.loads(mu.geometry_json)["hu_to_attenuation"])
        self.assertGreater(float(raw.samples.max()), 100.0 * float(mu.samples.max()))
        self.assertGreaterEqual(float(mu.samples.min()), 0.0)


if __name__ == "__main__":
    unittest.main()
