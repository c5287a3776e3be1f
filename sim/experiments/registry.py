"""The registry of experiments: what each one needs, how it runs at quick scale, and what it
contributes to the report. The command line's choices, ``reproduce``'s order and its report
table are read from here, so a new experiment is one module and one ``register`` call."""

from __future__ import annotations

import dataclasses
import difflib
import importlib
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from types import MappingProxyType

import numpy as np

from sim.io.files import write_json, write_text
from sim.render import RenderOptions

# The built-in experiments, in the order reproduce runs and reports them: one module each.
BUILTIN = (
    "fig3",
    "fig4",
    "fig5",
    "fig7",
    "fig8",
    "fig9",
    "fig10",
    "fig11",
    "fig12",
    "clutter",
    "scenes",
    "clutter_study",
    "models",
    "live",
    "antroutes",
    "antroutes_protocol",
    "conditions_study",
)


@dataclasses.dataclass(frozen=True)
class Why:
    """The measured cause of a difference between our number and the paper's: the measurement
    the experiment recorded at ``path`` of its results.json (keys joined by ``/``), said in words
    by ``text(record)`` (empty where there is nothing to explain). The report prints it under the
    table, citing ``path``, wherever the measurement is in the results (it is made at the paper's
    scale only)."""

    path: str
    text: Callable[[dict], str]


@dataclasses.dataclass(frozen=True)
class Row:
    """One line of the report's table: a number from the experiment's results.json (``path``,
    keys joined by ``/``) beside the paper's value, and optionally the paper's qualitative
    ``claim`` with ``holds(record) -> bool`` saying whether ours bears it out. A count of
    successes names what it is out of, ``of`` (a path in the results, a number, or a function of
    the results) and
    ``paper_of`` (the paper's), so that the report sets a rate beside a rate. ``why`` is the
    measured cause where ours differs from the paper."""

    label: str
    path: str
    paper: str
    claim: str | None = None
    holds: Callable[[dict], bool] | None = None
    of: str | int | Callable[[dict], int] | None = None
    paper_of: int | None = None
    why: "Why | None" = None

    def __post_init__(self):
        if (self.claim is None) != (self.holds is None):
            raise ValueError(f"row {self.label!r}: give both claim and holds, or neither")
        if self.paper_of is not None and self.of is None:
            raise ValueError(f"row {self.label!r}: paper_of needs of, what our count is out of")


@dataclasses.dataclass(frozen=True)
class Experiment:
    """What an experiment is, as the command line and ``reproduce`` need to know it.

    ``run(survey, out, **options) -> dict`` reads a ``SurveyViews`` of the survey ``regions``
    it names (``None``: the whole survey; ``()``: none, for a study that renders its own),
    writes its files into ``out`` and returns what goes into results.json, with the lines of
    its summary under ``"lines"``. ``renders``: it renders
    scenes of its own, so it takes ``render`` (a ``RenderOptions``); ``cache``: it keeps what
    it renders in a ``cache`` folder. ``quick`` holds the options of the reduced-scale run
    (empty: it has none, and a quick run runs it at the paper's scale and judges its claims);
    ``study``: one of our own studies (not a figure of the paper), which a full ``reproduce``
    runs at that quick scale and a quick one leaves out (its full form: ``scenefam experiment
    NAME``).
    ``figure`` is the PNG the report shows, ``claim`` the paper's claim it tests, and ``rows``
    its lines in the report's table. ``data``: the environment variable naming the folder of
    third-party data it reads; ``reproduce`` leaves it out, saying so, where that is not set."""

    name: str
    run: Callable[..., dict]
    figure: str
    claim: str
    regions: tuple[str, ...] | None = ("lab",)
    renders: bool = False
    cache: bool = False
    study: bool = False
    quick: Mapping = dataclasses.field(default_factory=dict)
    rows: tuple[Row, ...] = ()
    data: str = ""

    def __post_init__(self):
        if not self.name.isidentifier():
            raise ValueError(
                f"experiment name {self.name!r} must be a Python identifier (it names a folder and a "
                "command-line choice)"
            )
        if self.cache and not self.renders:
            raise ValueError(f"experiment {self.name!r}: cache=True is for experiments that render (renders=True)")
        object.__setattr__(self, "quick", MappingProxyType(dict(self.quick)))


_REGISTRY: dict[str, Experiment] = {}
_BUILTIN_LOADED = False


def _load_builtin() -> None:
    global _BUILTIN_LOADED
    if not _BUILTIN_LOADED:
        specs = [importlib.import_module(f"sim.experiments.{name}").SPEC for name in BUILTIN]
        _REGISTRY.update({spec.name: spec for spec in specs})
        _BUILTIN_LOADED = True


def register(spec: Experiment) -> Experiment:
    """Add an experiment (after the built-in ones); refused if its name is taken."""
    if not isinstance(spec, Experiment):
        raise TypeError(f"register takes an Experiment; got {type(spec).__name__}")
    _load_builtin()
    if spec.name in _REGISTRY:
        raise ValueError(f"an experiment named {spec.name!r} is already registered")
    _REGISTRY[spec.name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove an experiment added with ``register`` (the built-in ones stay)."""
    if name in BUILTIN:
        raise ValueError(f"{name!r} is a built-in experiment and cannot be removed")
    experiment(name)
    del _REGISTRY[name]


def experiments() -> dict[str, Experiment]:
    """Every experiment by name, in the order ``reproduce`` runs them."""
    _load_builtin()
    return dict(_REGISTRY)


def experiment(name: str) -> Experiment:
    """One experiment by name; an unknown name is refused with the valid ones."""
    known = experiments()
    if name not in known:
        close = difflib.get_close_matches(str(name), known, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"experiment {name!r} is not one of: {', '.join(known)}{hint}")
    return known[name]


def run_experiment(name: str, survey_file, out_dir, *, quick: bool = False, surveys=None, **kwargs) -> dict:
    """Run one experiment on a survey file; write its results into ``out_dir``. ``surveys``
    (a ``SurveyCache``) shares the survey's panoramas and views with other experiments."""
    from sim.experiments.base import SurveyViews

    spec = experiment(name)
    out = Path(out_dir)
    made = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    try:
        load = SurveyViews.load if surveys is None else surveys.load
        survey = None if spec.regions == () else load(survey_file, regions=spec.regions)  # () reads no survey
        options = {**(spec.quick if quick else {}), **kwargs}
        result = spec.run(survey, out, **options)
    except BaseException:
        if made and not any(out.iterdir()):
            out.rmdir()  # failed before writing anything: leave no empty folder
        raise
    seconds = time.perf_counter() - start
    record = {k: v for k, v in result.items() if k != "lines"}
    record.update(
        {
            "experiment": name,
            "landscape": str(survey_file),
            "quick": quick and bool(spec.quick),  # a figure with no reduced scale runs at the paper's
            "seconds": round(seconds, 2),
            "options": {
                k: v.to_dict() if isinstance(v, RenderOptions) else list(v) if isinstance(v, tuple) else v
                for k, v in options.items()
                if isinstance(v, (int, float, str, tuple, RenderOptions))
            },
        }
    )
    write_json(out / "results.json", jsonable(record))
    write_text(out / "summary.txt", "\n".join(result["lines"] + [f"wall time {seconds:.1f} s", ""]))
    return record


def jsonable(value):
    """Numpy scalars as Python numbers and keys as strings, as results.json holds them."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def runs_as_cells(spec: Experiment) -> bool:
    """Whether the experiment runs as cells that a ``scheduler`` option sends to Dask."""
    import inspect

    return "scheduler" in inspect.signature(spec.run).parameters
