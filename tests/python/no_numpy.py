"""no_numpy.py - runs a Python script as if NumPy were not installed
(tests/python/run_tests.py plugin): the script's own fallbacks, and the
package's, are what runs.

usage: python3 no_numpy.py SCRIPT [ARG]...
"""

import runpy
import sys

sys.modules["numpy"] = None  # type: ignore[assignment]  # import numpy now fails
script = sys.argv[1]
sys.argv = sys.argv[1:]
runpy.run_path(script, run_name="__main__")
