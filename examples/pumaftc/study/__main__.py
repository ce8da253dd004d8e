"""`python -m pumaftc.study`: the study's command line (`puma-study`)."""

import sys

from .engine import main

sys.exit(main())
