"""Runs the example of the README's "## Python" section, exactly as it is printed there."""
import contextlib
import io
import os
import re
import tempfile
import unittest

import numpy as np

README = os.environ.get("LFDRR_README", os.path.join(os.path.dirname(__file__), "..", "..", "README.md"))


def example():
    with open(README, encoding="utf-8") as f:
        text = f.read()
    section = re.search(r"^## Python\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    if not section:
        raise AssertionError(README + ": no '## Python' section")
    code = re.search(r"^```python\n(.*?)^```", section.group(1), re.S | re.M)
    if not code:
        raise AssertionError(README + ": no ```python block in the '## Python' section")
    return code.group(1)


class ReadmeTest(unittest.TestCase):
    def test_the_example_runs(self):
        code = example()
        self.assertIn("import lightfielddrr", code)
        names = {}
        out = io.StringIO()
        with tempfile.TemporaryDirectory() as folder:
            cwd = os.getcwd()
            os.chdir(folder)
            try:
                with contextlib.redirect_stdout(out):
                    exec(compile(code, README + " (## Python)", "exec"), names)
                self.assertTrue(os.path.isfile("slab.nrrd"))
            finally:
                os.chdir(cwd)
        lf = names["lf"]
        self.assertEqual(names["xray"].shape, (128, 128))
        self.assertEqual(names["xray"].dtype, np.float32)
        self.assertEqual(names["fast"].shape, (128, 128))
        # The registration it shows succeeds (xi < 10 %, as lfdrr evaluate counts success).
        self.assertLess(lf.total_error(names["pose"], names["result"]["pose"]), 10.0)
        self.assertIn("pose", out.getvalue())


if __name__ == "__main__":
    unittest.main()
