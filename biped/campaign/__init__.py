"""Terrain stress-test campaigns: a grid of conditions times seeded episodes, on dask.

A campaign (:func:`run_campaign`) runs every condition of a :class:`CampaignSpec` (terrain x
step height x where it starts x landing controller x feet x sensor noise) for its seeds
(``0 .. episodes-1``, or the ranges and lists of ``--seeds``: tuning seeds 0-99,999,
evaluation seeds 100,000 and up) on a ``dask.distributed`` cluster and appends each
finished episode at once to ``results.jsonl`` (:mod:`biped.campaign.store`), so a crash
loses nothing that finished and a resume runs only the missing episodes. Everything in a
row but its ``wall_clock`` entry is deterministic: the same seeds give the same rows. Each
episode runs in a child process of its worker within a wall-clock limit
(:mod:`biped.campaign.sandbox`): one past it is a failed row, cause ``timeout``.

The summary (:mod:`biped.campaign.stats`, :mod:`biped.campaign.report`) gives per
condition the success rate with its Wilson score interval, the median peak impact and the
failure causes, per condition family the largest step height crossed at least 90 % of the
time (``max_height_at_90_m``, :func:`height_ladders`), and pairs the conditions that walk
the same course seed by seed (McNemar's exact test on the seeds only one of them
crossed). :func:`run_tasks` runs any function over tasks on the same kind of local cluster
(the benchmarks use it). The command line is ``biped stress`` (:mod:`biped.campaign.cli`).

Modules: :mod:`~biped.campaign.grid` (conditions and their keys), :mod:`~biped.campaign.spec`
(the grid), :mod:`~biped.campaign.episode` (one episode and its row),
:mod:`~biped.campaign.store` (the results file), :mod:`~biped.campaign.stats`,
:mod:`~biped.campaign.report`, :mod:`~biped.campaign.cluster` (dask),
:mod:`~biped.campaign.sandbox` (an episode's process and its deadline),
:mod:`~biped.campaign.runner` (a campaign), :mod:`~biped.campaign.ranges` (the option
values: seed ranges, height ladders), :mod:`~biped.campaign.cli`.
"""

from biped.campaign.cli import add_stress_parser, cmd_stress, main_for_tests
from biped.campaign.cluster import local_cluster, run_tasks
from biped.campaign.episode import (
    SUCCESS_OUTCOME,
    WALL_CLOCK_METRICS,
    EpisodeFn,
    EpisodeOutcome,
    classify,
    run_episode,
)
from biped.campaign.grid import COURSE_FIELDS, FEET, KEYLESS, LANDINGS, Condition
from biped.campaign.report import PLOT_FILE, SUMMARY_JSON, SUMMARY_MD
from biped.campaign.runner import CampaignProgress, ProgressBar, run_campaign
from biped.campaign.spec import CampaignSpec
from biped.campaign.stats import (
    LADDER_THRESHOLD,
    Z95,
    height_ladders,
    mcnemar_exact_p,
    paired_comparisons,
    summarize,
    wilson_interval,
)
from biped.campaign.store import RESULTS_FILE, ResultsFileError, load_results

__all__ = [
    "COURSE_FIELDS",
    "FEET",
    "KEYLESS",
    "LADDER_THRESHOLD",
    "LANDINGS",
    "PLOT_FILE",
    "RESULTS_FILE",
    "SUCCESS_OUTCOME",
    "SUMMARY_JSON",
    "SUMMARY_MD",
    "WALL_CLOCK_METRICS",
    "Z95",
    "CampaignProgress",
    "CampaignSpec",
    "Condition",
    "EpisodeFn",
    "EpisodeOutcome",
    "ProgressBar",
    "ResultsFileError",
    "add_stress_parser",
    "classify",
    "cmd_stress",
    "height_ladders",
    "load_results",
    "local_cluster",
    "main_for_tests",
    "mcnemar_exact_p",
    "paired_comparisons",
    "run_campaign",
    "run_episode",
    "summarize",
    "run_tasks",
    "wilson_interval",
]
