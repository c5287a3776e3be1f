"""The experiments: every figure of the paper and the studies that go past it, one module each.

Each module declares ``SPEC``, an ``Experiment``: its name, the survey regions it reads, whether
it renders, its quick settings, its figure, the paper's claim and its rows in the report. The
command line's choices, ``reproduce``'s order and the report's table come from this registry;
``register`` adds an experiment of your own."""

from sim.experiments.base import SurveyViews, months_later
from sim.experiments.registry import (
    BUILTIN,
    Experiment,
    Row,
    Why,
    experiment,
    experiments,
    register,
    run_experiment,
    unregister,
)

__all__ = [
    "BUILTIN",
    "Experiment",
    "Row",
    "SurveyViews",
    "Why",
    "experiment",
    "experiments",
    "months_later",
    "register",
    "run_experiment",
    "unregister",
]
