"""Figures: familiarity maps and world plans (matplotlib PNG) and run videos (MP4)."""
