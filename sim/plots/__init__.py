"""Figures: familiarity maps and world plans (matplotlib PNG) and run videos (MP4)."""


def pyplot():
    """matplotlib's ``pyplot`` on the Agg backend (no screen), for every figure scenefam draws:
    import it through here, so that no figure ever asks for a display."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
