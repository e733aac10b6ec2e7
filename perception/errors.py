"""The one error perception raises for bad input."""

from __future__ import annotations


class PlanError(ValueError):
    """A plan, map YAML or annotation file cogmap cannot use.

    The message is one line naming the file, what is wrong with it and what to do, e.g.
    ``plan.png: image is all black (no free space); check 'negate' in plan.yaml``.
    The CLI prints it without a traceback and exits with code 2.
    """

    def __init__(self, path: object, problem: str, fix: str | None = None):
        self.path = str(path) if path is not None else None
        self.problem = problem
        self.fix = fix
        head = f"{self.path}: {problem}" if self.path else problem
        super().__init__(f"{head}; {fix}" if fix else head)
