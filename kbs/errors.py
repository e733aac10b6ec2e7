"""Errors a user can act on. The CLI prints them on one line and exits with code 2."""

from __future__ import annotations


class UserError(Exception):
    """Bad input from a user: a rule file, a question, an unknown room, a missing plan.

    ``path`` names the file at fault when there is one; the message says what is wrong and
    what to change. ``exit_code`` is what the CLI returns (2 = usage / input error).
    """

    exit_code = 2

    def __init__(self, message: str, path: object | None = None):
        self.path = str(path) if path is not None else None
        super().__init__(f"{self.path}: {message}" if self.path else message)


class RuleError(UserError):
    """A rule file that does not pass ``cogmap rules check``; ``problems`` lists each one as
    ``(file, line, message)``."""

    def __init__(self, problems: list[tuple[str, int | None, str]]):
        self.problems = list(problems)
        lines = [f"{f}:{ln}: {msg}" if ln else f"{f}: {msg}" for f, ln, msg in self.problems]
        super().__init__("; ".join(lines) if len(lines) == 1 else
                         f"{len(lines)} problems in the rule files:\n  " + "\n  ".join(lines))


class NotBuiltYet(UserError):
    """A part of cogmap that does not exist yet; says which, never a made-up answer."""

    exit_code = 3
