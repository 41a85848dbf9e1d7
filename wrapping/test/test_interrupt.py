"""Ctrl-C in a long call: the module raises KeyboardInterrupt within about a second, leaves no partial file, and
the interpreter goes on (the module installs no signal handler of its own and never ends the process)."""
import os
import signal
import tempfile
import threading
import time
import unittest

import lightfielddrr as lf
import lfdrr_fixtures as fx


def interrupt_main_thread():
    signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)


class InterruptTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ct = lf.read_ct(fx.path("ct.mha"))
        cls.geometry = lf.Geometry.read(fx.path("geometry.json"))

    def setUp(self):
        self.assertIs(signal.getsignal(signal.SIGINT), signal.default_int_handler)

    def tearDown(self):
        signal.signal(signal.SIGINT, signal.default_int_handler)

    def test_compute_slab_stops_within_a_second_and_the_interpreter_goes_on(self):
        # 16x16 x 512x512 samples: seconds of work, stopped after 0.3 s by Python's own SIGINT handler.
        timer = threading.Timer(0.3, interrupt_main_thread)
        start = time.monotonic()
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            lf.compute_slab(self.ct, self.geometry, focal_size=(16, 16), image_size=(512, 512), threads=fx.THREADS)
        stopped = time.monotonic() - start
        timer.join()
        self.assertLess(stopped, 0.3 + 1.0)
        self.assertIs(signal.getsignal(signal.SIGINT), signal.default_int_handler)
        # And on: the same call, uninterrupted, gives the slab the tool computes.
        slab = lf.compute_slab(self.ct, self.geometry, focal_size=fx.FOCAL_SIZE, image_size=fx.IMAGE_SIZE,
                               threads=fx.THREADS)
        self.assertEqual(slab.samples.tobytes(), fx.read_nrrd(fx.path("slab.nrrd")).tobytes())

    def test_slab_write_stops_and_leaves_no_file(self):
        slab = lf.compute_slab(self.ct, self.geometry, focal_size=(8, 8), image_size=(512, 512), threads=fx.THREADS)
        with tempfile.TemporaryDirectory() as folder:
            target = os.path.join(folder, "slab.nrrd")
            writing = lambda: any(".tmp" in name for name in os.listdir(folder))
            raised = []

            # Raises once, and only while the temporary exists: a signal that lands in Python code before or
            # after the write is ignored, so that the test does not depend on timing.
            def handler(signum, frame):
                if not raised and writing():
                    raised.append(True)
                    raise KeyboardInterrupt

            signal.signal(signal.SIGINT, handler)
            done = threading.Event()

            def keep_interrupting():
                while not done.is_set():
                    interrupt_main_thread()
                    time.sleep(0.001)

            sender = threading.Thread(target=keep_interrupting)
            sender.start()
            try:
                with self.assertRaises(KeyboardInterrupt):
                    for _ in range(100):  # each write takes tens of ms: one of them is caught in the middle
                        slab.write(target)
                        os.remove(target)
            finally:
                done.set()
                sender.join()
            self.assertEqual(raised, [True])
            self.assertEqual(os.listdir(folder), [])
            # And on: the write, uninterrupted, round-trips.
            slab.write(target)
            self.assertEqual(os.listdir(folder), ["slab.nrrd"])
            self.assertEqual(lf.Slab.read(target).samples.tobytes(), slab.samples.tobytes())

    def test_after_writes_ctrl_c_still_interrupts_a_blocking_read(self):
        # Python installs SIGINT without SA_RESTART, so that a blocking read returns EINTR and KeyboardInterrupt is
        # raised; a library that put back the handler with std::signal would add SA_RESTART and the read would go
        # on blocking. A writer answers after 5 s, so that such a failure is a failed test, not a hang.
        slab = lf.compute_slab(self.ct, self.geometry, focal_size=(2, 2), image_size=(16, 16), threads=fx.THREADS)
        with tempfile.TemporaryDirectory() as folder:
            slab.write(os.path.join(folder, "slab.nrrd"))
            self.geometry.write(os.path.join(folder, "geometry.json"))
        reader, writer = os.pipe()
        timer = threading.Timer(0.3, interrupt_main_thread)
        rescue = threading.Timer(5.0, lambda: os.write(writer, b"x"))
        timer.start()
        rescue.start()
        start = time.monotonic()
        try:
            with self.assertRaises(KeyboardInterrupt):
                os.read(reader, 1)
        finally:
            timer.join()
            rescue.cancel()
            os.close(reader)
            os.close(writer)
        self.assertLess(time.monotonic() - start, 3.0)


if __name__ == "__main__":
    unittest.main()
