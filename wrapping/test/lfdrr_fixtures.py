"""Inputs and reference outputs made by the lfdrr command-line tool, shared by the Python tests.

The tool is the C++ reference: each test computes the same thing through the lightfielddrr module and
compares it with what the tool wrote. Its float images are read back here with NumPy alone (MetaImage and
NRRD, uncompressed), not through the module under test.
"""
import atexit
import json
import os
import shutil
import subprocess
import tempfile

import numpy as np

LFDRR = os.environ.get("LFDRR_EXECUTABLE", "")
POSE = (2.0, 0.0, -3.0, 0.0, 0.0, 1.5)
THREADS = 2
PHANTOM_SIZE = 64
DETECTOR = (64, 64)
DETECTOR_SPACING = 4.0
FOCAL_SIZE = (8, 8)
IMAGE_SIZE = (64, 64)

_folder = None


def lfdrr(*args, statuses=(0,)):
    """Runs the tool; fails the test with its output unless it exits with one of `statuses` (0: succeeded; 3, 4: a
    registration's answer at its range's limit, or weak, RESULT.json written)."""
    if not LFDRR or not os.access(LFDRR, os.X_OK):
        raise RuntimeError("LFDRR_EXECUTABLE must name the built lfdrr tool (ctest sets it), not %r" % LFDRR)
    run = subprocess.run([LFDRR] + [str(a) for a in args], capture_output=True, text=True)
    if run.returncode not in statuses:
        raise RuntimeError("lfdrr %s failed (%d): %s%s" % (" ".join(map(str, args)), run.returncode, run.stdout,
                                                        run.stderr))
    return run.stdout


def pose_text(pose):
    return ",".join(repr(float(p)) for p in pose)


def files():
    """A folder of the tool's outputs on the phantom, made once per process."""
    global _folder
    if _folder is not None:
        return _folder
    folder = tempfile.mkdtemp(prefix="lfdrr_python_")
    atexit.register(shutil.rmtree, folder, True)
    p = lambda name: os.path.join(folder, name)
    lfdrr("phantom", "--size", PHANTOM_SIZE, "-o", p("ct.mha"))
    lfdrr("geometry", "--sad", 1000, "--sid", 1500, "--gantry", 0, "--detector", "%dx%d" % DETECTOR, "--spacing",
          DETECTOR_SPACING, "--ct", p("ct.mha"), "-o", p("geometry.json"))
    pose = pose_text(POSE)
    lfdrr("drr", "--ct", p("ct.mha"), "--geometry", p("geometry.json"), "--pose", pose, "--threads", THREADS, "-o",
          p("drr_rc.mha"))
    lfdrr("drr", "--ct", p("ct.mha"), "--geometry", p("geometry.json"), "--pose", pose, "--raw", "--serial", "-o",
          p("drr_raw.mha"))
    lfdrr("slab", "--ct", p("ct.mha"), "--geometry", p("geometry.json"), "--focal-size", "%dx%d" % FOCAL_SIZE,
          "--image-size", "%dx%d" % IMAGE_SIZE, "--threads", THREADS, "-o", p("slab.nrrd"))
    lfdrr("drr", "--slab", p("slab.nrrd"), "--geometry", p("geometry.json"), "--pose", pose, "--threads", THREADS,
          "-o", p("drr_lf.mha"))
    _folder = folder
    return folder


def path(name):
    return os.path.join(files(), name)


def read_json(name):
    with open(path(name)) as f:
        return json.load(f)


def read_mha(file_name):
    """An uncompressed float MetaImage (as lfdrr writes DRRs) as a (rows, columns) float32 array."""
    with open(file_name, "rb") as f:
        data = f.read()
    key = data.index(b"ElementDataFile")
    end = data.index(b"\n", key) + 1
    header = {}
    for line in data[:end].decode("ascii").splitlines():
        key, _, value = line.partition("=")
        header[key.strip()] = value.strip()
    assert header["ElementType"] == "MET_FLOAT", header
    assert header.get("CompressedData", "False") == "False", header
    assert header.get("BinaryDataByteOrderMSB", "False") == "False", header
    assert header["ElementDataFile"] == "LOCAL", header
    size = [int(s) for s in header["DimSize"].split()]
    return np.frombuffer(data[end:], dtype="<f4").reshape(size[::-1])


def read_nrrd(file_name):
    """A raw little-endian float NRRD (as lfdrr writes slabs) as an array, slowest axis first."""
    with open(file_name, "rb") as f:
        data = f.read()
    end = data.index(b"\n\n") + 2
    header = {}
    for line in data[:end].decode("ascii", "replace").splitlines()[1:]:
        if ":" in line and not line.startswith("#"):
            k, v = line.split(":", 1)
            header[k.strip()] = v.strip("= ").strip()
    assert header["type"] == "float", header
    assert header["encoding"] == "raw", header
    assert header.get("endian", "little") == "little", header
    size = [int(s) for s in header["sizes"].split()]
    return np.frombuffer(data[end:], dtype="<f4").reshape(size[::-1])
