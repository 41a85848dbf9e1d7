"""Hostile files raise lightfielddrr.Error at once, with one line naming the file; the interpreter lives on.

A FIFO with no writer, a device or a folder given as a file is refused before anything opens it (a FIFO would
block the open); text files beyond their bound are refused from their size; slab headers with byteskip, lineskip
or a detached data file give the samples written; fields and encodings the reader does not honour are refused;
a slab computed with another mu_water than the CT's is refused by register(ct=, slab=).
"""
import os
import tempfile
import threading
import time
import unittest

import numpy as np

import lightfielddrr as lf
import lfdrr_fixtures as fx


class HostileFileTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.TemporaryDirectory()
        cls.geometry = lf.Geometry.read(fx.path("geometry.json"))
        cls.slab = lf.Slab.read(fx.path("slab.nrrd"))
        with open(fx.path("slab.nrrd"), "rb") as f:
            raw = f.read()
        end = raw.index(b"\n\n")
        cls.header, cls.samples = raw[: end + 1], raw[end + 2:]

    @classmethod
    def tearDownClass(cls):
        cls.folder.cleanup()

    def path(self, name):
        return os.path.join(self.folder.name, name)

    def write(self, name, data):
        with open(self.path(name), "wb") as f:
            f.write(data)
        return self.path(name)

    def assertRefused(self, path, problem, function, *args, **kwargs):
        start = time.monotonic()
        with self.assertRaises(lf.Error) as caught:
            function(*args, **kwargs)
        message = str(caught.exception)
        self.assertIn(path, message)
        self.assertIn(problem, message)
        self.assertNotIn("\n", message)
        self.assertLess(time.monotonic() - start, 5.0)

    def test_a_fifo_is_refused_without_being_opened(self):
        fifo = self.path("fifo")
        os.mkfifo(fifo)
        opened = []
        stop = threading.Event()

        def watch():  # a writer's non-blocking open succeeds only while a reader holds the FIFO open
            while not stop.is_set():
                try:
                    os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
                    opened.append(True)
                except OSError:
                    pass
                time.sleep(0.002)

        watcher = threading.Thread(target=watch)
        watcher.start()
        try:
            problem = "not a regular file (a FIFO)"
            self.assertRefused(fifo, problem, lf.Geometry.read, fifo)
            self.assertRefused(fifo, problem, lf.Slab.read, fifo)
            self.assertRefused(fifo, problem, lf.read_ct, fifo)
            self.assertRefused(fifo, problem, lf.read_radiograph, fifo)
            self.assertRefused(fifo, problem, lf.read_xray, fifo, self.geometry)
        finally:
            stop.set()
            watcher.join()
        self.assertFalse(opened, "a reader opened the FIFO")

    def test_devices_and_folders_are_refused(self):
        self.assertRefused("/dev/zero", "a character device", lf.Geometry.read, "/dev/zero")
        self.assertRefused("/dev/zero", "a character device", lf.Slab.read, "/dev/zero")
        self.assertRefused(self.folder.name, "not a regular file (a folder)", lf.Geometry.read, self.folder.name)
        self.assertRefused(self.folder.name, "not a regular file (a folder)", lf.Slab.read, self.folder.name)

    def test_a_geometry_beyond_its_bound_is_refused(self):
        big = self.write("big.json", b"{")
        os.truncate(big, (16 << 20) + 1)
        self.assertRefused(big, "larger than 16 MiB", lf.Geometry.read, big)

    def test_slab_headers_are_read_as_written(self):
        expected = np.array(self.slab.samples)
        self.write("data.raw", self.samples)
        honoured = {
            "byteskip.nrrd": self.header + b"byteskip: 12\n\n" + bytes(12) + self.samples,
            "lineskip.nrrd": self.header + b"lineskip: 2\n\none\ntwo\n" + self.samples,
            "detached.nhdr": self.header + b"data file: data.raw\n",
        }
        for name, data in honoured.items():
            slab = lf.Slab.read(self.write(name, data))
            np.testing.assert_array_equal(np.array(slab.samples), expected, err_msg=name)
        hexed = self.header.replace(b"encoding: raw", b"encoding: hex")
        refused = {
            "hex.nrrd": (hexed + b"\n" + self.samples, "the NRRD encoding 'hex' is not supported"),
            "list.nhdr": (self.header + b"data file: LIST\ndata.raw\n", "detached data is not supported"),
            "colour.nrrd": (self.header + b"colour: blue\n\n" + self.samples, "'colour' is not a NRRD field"),
        }
        for name, (data, problem) in refused.items():
            path = self.write(name, data)
            self.assertRefused(path, problem, lf.Slab.read, path)

    def test_a_slab_of_another_mu_water_is_refused_with_the_ct(self):
        ct = lf.read_ct(fx.path("ct.mha"))
        slab = lf.compute_slab(ct, self.geometry, focal_size=(4, 4), image_size=(16, 16), mu_water=0.03,
                               threads=fx.THREADS)
        radiograph = lf.read_radiograph(fx.path("drr_rc.mha"))
        with self.assertRaises(lf.Error) as caught:
            lf.register(radiograph=radiograph, geometry=self.geometry, ct=ct, slab=slab, threads=fx.THREADS)
        message = str(caught.exception)
        self.assertIn("mu_water 0.03", message)
        self.assertIn("mu_water 0.02", message)
        self.assertNotIn("\n", message)


if __name__ == "__main__":
    unittest.main()
