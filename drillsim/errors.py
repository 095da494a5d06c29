"""Exception classes and the exit codes the CLI maps them to.

Library code raises these; only the CLI prints and exits.
"""

from __future__ import annotations

from dataclasses import dataclass, field

EXIT_OK = 0
EXIT_INVALID_INPUT = 2
EXIT_SIMULATION_FAILED = 3
EXIT_INTERRUPTED = 130


class DrillsimError(Exception):
    """Base class of every error drillsim raises on purpose."""

    exit_code = 1


@dataclass
class Problem:
    """One problem in an input file: where it is and what would be valid."""

    path: str  # dotted YAML path, e.g. "string.0.od"
    message: str
    line: int | None = None  # 1-based line in the YAML file, when known
    column: int | None = None

    def __str__(self) -> str:
        where = self.path or "<root>"
        if self.line is not None:
            where += f" (line {self.line})"
        return f"{where}: {self.message}"


class ConfigError(DrillsimError):
    """The well plan (or a study file) is invalid. Carries every problem found."""

    exit_code = EXIT_INVALID_INPUT

    def __init__(self, problems: list[Problem] | str, source: str | None = None):
        if isinstance(problems, str):
            problems = [Problem(path="", message=problems)]
        self.problems = problems
        self.source = source
        super().__init__(self.format())

    def format(self) -> str:
        head = f"invalid input in {self.source}" if self.source else "invalid input"
        lines = [f"{head}: {len(self.problems)} problem(s)"]
        lines += [f"  - {p}" for p in self.problems]
        return "\n".join(lines)


class FieldDataError(DrillsimError):
    """A field-data file cannot be used as given."""

    exit_code = EXIT_INVALID_INPUT


class OutputError(DrillsimError):
    """An output path cannot be written before the run starts."""

    exit_code = EXIT_INVALID_INPUT


@dataclass
class _SolverInfo:
    time: float | None = None
    node: int | None = None
    detail: dict = field(default_factory=dict)


class SolverError(DrillsimError):
    """The simulation failed: non-finite state or instability, with time and place."""

    exit_code = EXIT_SIMULATION_FAILED

    def __init__(self, message: str, time: float | None = None, node: int | None = None):
        self.time = time
        self.node = node
        super().__init__(message)


class SimulationInterrupted(DrillsimError):
    """SIGINT or SIGTERM arrived; what was computed is kept, marked incomplete."""

    exit_code = EXIT_INTERRUPTED
