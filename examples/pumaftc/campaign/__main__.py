"""`python -m pumaftc.campaign FILE`: the campaign's command line (`puma-campaign`)."""

import sys

from .engine import main

sys.exit(main())
