"""The paper study: every scenario of the scenario files (examples/scenarios/*.toml) through
the two FMUs, with recordings, tables, plots and report.md.

    from pumaftc import study
    result = study.run(["examples/scenarios/05_fault_cases.toml"], workers=2)
    result.report                # out/study/report.md
    result.table()               # one row per run (pyarrow)

- `run` (and the command line `puma-study`, `python -m pumaftc.study`): `engine`;
- the scenario files: `scenarios` (`load_study`, `Scenario`, `Study`);
- the task a worker runs for one scenario: `task`;
- report.md, its figures and its reading of the paper's claims: `report`;
- the study's wall time on 1 against N workers: `python -m pumaftc.study.speed`.
"""

from .engine import StudyResult, main, run, run_all, run_scenario, write_run
from .scenarios import Scenario, Study, load_study
from .task import DIVERGED_RAD, RECOVERED_RAD, Task, metrics, read_table, run_task

__all__ = [
    "DIVERGED_RAD",
    "RECOVERED_RAD",
    "Scenario",
    "Study",
    "StudyResult",
    "Task",
    "load_study",
    "main",
    "metrics",
    "read_table",
    "run",
    "run_all",
    "run_scenario",
    "run_task",
    "write_run",
]
