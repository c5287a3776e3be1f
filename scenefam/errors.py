"""The base of the errors a user can act on (a bad spec, a missing GL library, a locked output):
the command line reports these, and bad values (ValueError), in one line; anything else is a
bug and keeps its traceback."""


class ScenefamError(Exception):
    """An error whose message tells the user what to change."""
