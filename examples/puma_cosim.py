#!/usr/bin/env python3
"""Runs PumaPlant.fmu and PumaController.fmu connected, with fmpy (the command line of
`puma_tasks.cosim`, whose API this module re-exports):

    python examples/puma_cosim.py --t-end 6 --step 0.001 \
        --controller mode=hybrid preset=tuned --plant fault.kind=constant --csv run.csv
"""
from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from puma_tasks.cosim import (DEFAULT_CONTROLLER, DEFAULT_PLANT, CosimError, FmuHandle, Result,  # noqa: E402,F401
                              _parse_assignments, choices, main, simulate)

if __name__ == "__main__":
    sys.exit(main())
