"""Errors raised by the core; each carries a one-line message naming the offending field."""


class PkmError(Exception):
    """Base class of every error the CLI reports as a one-line message."""


class ConfigError(PkmError):
    """A configuration value is missing, malformed or out of its valid range."""


class WorkspaceError(PkmError):
    """A reference lies outside the robot's workspace or actuator strokes."""


class EndStopError(PkmError):
    """An actuator reached a mechanical end stop during a run."""


class GainError(ConfigError):
    """A controller gain is negative, non-finite or makes the closed loop unstable."""


class RatingError(PkmError):
    """An actuator exceeded a continuous rating (speed, current, voltage) under ``stop``."""


class RunStoppedError(PkmError):
    """A run ended on an error (a node died, the plant failed) before it recorded anything
    its results could come from; the message is the run's reason."""
