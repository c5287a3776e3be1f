"""Familiarity models behind one seam (``FamiliarityModel`` learns, ``Learned`` scores every
turn of a batch of views): the paper's perfect memory and the field's others, by name."""

from __future__ import annotations

from typing import Any

from scenefam.models.base import FamiliarityModel, LazyTable, Learned, MatchTable, NodeTable, best_turns
from scenefam.models.fourier import FourierAmplitude
from scenefam.models.infomax import InfoMax
from scenefam.models.mushroom import MushroomBody
from scenefam.models.perfect import PerfectMemory, SequenceMemory

#: Every model by the name results record.
MODELS: dict[str, type[FamiliarityModel]] = {
    m.name: m for m in (PerfectMemory, SequenceMemory, InfoMax, MushroomBody, FourierAmplitude)
}


def make_model(name: str, **options: Any) -> FamiliarityModel:
    """The model ``name`` (one of ``MODELS``) with ``options``; an unknown name or option is
    refused, naming it and what is allowed."""
    import dataclasses

    if name not in MODELS:
        raise ValueError(f"model={name!r} is not a familiarity model; choose one of: {', '.join(map(repr, MODELS))}")
    cls = MODELS[name]
    allowed = [f.name for f in dataclasses.fields(cls)]
    unknown = [k for k in options if k not in allowed]
    if unknown:
        raise ValueError(
            f"{name} has no option {unknown[0]!r}; its options are: {', '.join(allowed) if allowed else 'none'}"
        )
    return cls(**options)


def model_from_dict(record: dict) -> FamiliarityModel:
    """The model a results file records (``FamiliarityModel.to_dict``)."""
    options = dict(record)
    return make_model(options.pop("name"), **options)


__all__ = [
    "MODELS",
    "FamiliarityModel",
    "FourierAmplitude",
    "InfoMax",
    "LazyTable",
    "Learned",
    "MatchTable",
    "MushroomBody",
    "NodeTable",
    "PerfectMemory",
    "SequenceMemory",
    "best_turns",
    "make_model",
    "model_from_dict",
]
