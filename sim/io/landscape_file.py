"""Deprecated: the old name of ``sim.io.survey_file``, kept one release."""

from scenefam._renamed import renamed

__getattr__ = renamed(
    __name__,
    "sim.io.survey_file",
    {
        "Landscape": "SurveyFile",
        "LandscapeError": "SurveyFileError",
        "open_landscape": "open_survey_file",
        "write_landscape": "write_survey_file",
    },
)
