"""User-facing errors: one line naming the key path, the value and what was expected."""

from __future__ import annotations


class UserError(Exception):
    """Bad input. The CLI prints ``str(err)`` on one line and exits with code 2."""

    def __init__(self, path: str, value: object, expected: str):
        self.path = path
        self.value = value
        self.expected = expected
        shown = repr(value)
        if len(shown) > 80:
            shown = shown[:77] + "..."
        super().__init__(f"{path}: got {shown}, expected {expected}")

    def with_prefix(self, prefix: str) -> UserError:
        path = f"{prefix}.{self.path}" if self.path else prefix
        return UserError(path, self.value, self.expected)
