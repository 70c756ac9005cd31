"""The library's exception types: one line naming the key path, the value and what was expected.

Every layer raises a subclass of :class:`SuspbenchError` (a :class:`ValueError`) for bad input; the CLI
(``suspbench.cli.common.user_errors``) turns any of them into a one-line message with exit code 2, and a
library user can catch them as plain ``ValueError``:

=====================  ==================================================================================
type                   raised by
=====================  ==================================================================================
:class:`ConfigError`   ``config`` (config files, ``--set`` overrides) and the optimisers' settings
                       (``optimise.pso``, ``optimise.de``, ``optimise.space``)
:class:`NetlistError`  ``physics.netlist`` and ``physics.vehicle`` (malformed netlists and layouts)
:class:`ResultsError`  ``report`` (results directories, measured-data files, report options)
:class:`UsageError`    ``cli`` (a command-line flag)
=====================  ==================================================================================

Examples
--------
>>> err = ConfigError("road.speed", -3.0, "a speed > 0")
>>> str(err)
'road.speed: got -3.0, expected a speed > 0'
>>> isinstance(err, ValueError), str(err.with_prefix("sweep[0]"))
(True, 'sweep[0].road.speed: got -3.0, expected a speed > 0')
"""

from __future__ import annotations


class SuspbenchError(ValueError):
    """Bad input: ``str(err)`` is one line, ``{path}: got {value!r}, expected {expected}``.

    Parameters
    ----------
    path : str
        Where the value came from: a dotted config key, a file name, ``line N``, a CLI flag.
    value : object
        The offending value (its ``repr`` is shortened to 80 characters).
    expected : str
        What would have been accepted.
    """

    def __init__(self, path: str, value: object, expected: str):
        self.path = path
        self.value = value
        self.expected = expected
        shown = repr(value)
        if len(shown) > 80:
            shown = shown[:77] + "..."
        super().__init__(f"{path}: got {shown}, expected {expected}")

    def with_prefix(self, prefix: str) -> SuspbenchError:
        """The same error (same type) with ``prefix`` put in front of its path."""
        path = f"{prefix}.{self.path}" if self.path else prefix
        return type(self)(path, self.value, self.expected)


class ConfigError(SuspbenchError):
    """A config value (file, ``--set`` override or optimiser setting) that cannot be used."""


class NetlistError(SuspbenchError):
    """A malformed netlist: path is ``line N`` or an element name (the caller prefixes its config key)."""


class ResultsError(SuspbenchError):
    """A results directory, measured-data file or report option that cannot be used."""


class UsageError(SuspbenchError):
    """A command-line flag with a bad value (raised by ``suspbench.cli``)."""


#: The name the config layer has always used; every library error is one.
UserError = SuspbenchError


def one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    """A Python warning as one clean line on stderr, ``warning: <message>`` (no source line): the
    ``warnings.showwarning`` of the CLI and of the runner's worker processes."""
    import sys

    text = " ".join(str(message).split())
    print(f"warning: {text}", file=sys.stderr if file is None else file, flush=True)


__all__ = [
    "ConfigError",
    "NetlistError",
    "ResultsError",
    "SuspbenchError",
    "UsageError",
    "UserError",
    "one_line_warning",
]
