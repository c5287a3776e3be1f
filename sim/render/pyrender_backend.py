"""Deprecated: the old name of ``sim.render.pyrender_renderer``, kept one release."""

from scenefam._renamed import renamed

__getattr__ = renamed(__name__, "sim.render.pyrender_renderer")
