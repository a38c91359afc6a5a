"""Errors the project raises on purpose.

`InputError` means the question cannot be asked (bad parameters, an unreachable load);
`ConvergenceError` means a solver gave up, with its diagnostics in the message.
"""


class InputError(ValueError):
    """Invalid input: the message says which parameter and why."""


class ConvergenceError(RuntimeError):
    """A solver did not converge: the message carries its diagnostics."""
