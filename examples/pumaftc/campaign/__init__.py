"""The fault-tolerance campaign: per cell of a campaign file (law × joint × fault shape × sign
× payload …) the largest fault the arm tolerates, found by search, or the pass probability
of random faults, through the Rust master on the FMU archives.

    from pumaftc import campaign
    result = campaign.run("examples/campaigns/envelope.toml", workers=2)
    result.cells                 # one row per cell (pyarrow): status, critical value, …
    result.runs                  # one row per run of the dataset (pyarrow)
    result.report                # out/campaign/envelope/report.md

- `run` (and the command line `puma-campaign`, `python -m pumaftc.campaign`): `engine`;
- the campaign files (TOML), checked against the FMUs' variables: `file` (`load`);
- the boundary search and the Monte Carlo design: `search`;
- the dataset (Parquet, resumable): `data` (`read` a dataset folder as one table);
- a run and the tasks a worker runs: `task`;
- report.md: `report`; the campaign's speed: `python -m pumaftc.campaign.speed`.
"""

from .data import read
from .engine import CampaignResult, cell_table, main, metric_difference, run
from .file import Campaign, CampaignError, load
from .task import Run

__all__ = [
    "Campaign",
    "CampaignError",
    "CampaignResult",
    "Run",
    "cell_table",
    "load",
    "main",
    "metric_difference",
    "read",
    "run",
]
