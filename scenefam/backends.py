"""Deprecated: the old name of ``scenefam.kernels`` (the SAD kernels), kept one release."""

from scenefam._renamed import renamed

__getattr__ = renamed(
    __name__,
    "scenefam.kernels",
    {"BACKENDS": "KERNELS", "available_backends": "available_kernels", "resolve_backend": "resolve_kernel"},
)
