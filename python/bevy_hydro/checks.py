"""Scenario checks from Python: run a scenario file's expectations (its ``expect: [...]``
section) as ``hydro-headless test`` does, for a pytest suite::

    import bevy_hydro

    def test_my_auv_turns_as_before():
        bevy_hydro.assert_scenario("scenarios/my_auv_turn.ron")

A failing check raises ``AssertionError`` whose message is the table ``hydro-headless test``
prints (scenario, check, measured, expected, kind, result). ``pytest --junitxml`` then reports
one test per scenario; :func:`check` gives each check's figures for finer reports.
"""

import json
from dataclasses import dataclass, field
from os import PathLike
from typing import List, Optional, Union

from ._hydro import check_scenario


@dataclass(frozen=True)
class CheckResult:
    """One check: its name (with the vehicle in a fleet), kind (``validation``, ``analytic``
    or ``regression``), source, the measured value (SI; ``None`` where the run gave none) and
    how the report writes both values."""

    name: str
    vehicle: Optional[str]
    kind: str
    source: Optional[str]
    measured: Optional[float]
    measured_text: str
    expected: str
    passed: bool


@dataclass(frozen=True)
class CheckReport:
    """The checks of one scenario, and the table ``hydro-headless test`` prints for them."""

    scenario: str
    results: List[CheckResult] = field(default_factory=list)
    table: str = ""

    @property
    def passed(self) -> bool:
        """Whether every check passed."""
        return all(r.passed for r in self.results)

    @property
    def failures(self) -> List[CheckResult]:
        """The checks that failed."""
        return [r for r in self.results if not r.passed]


def check(path: Union[str, PathLike]) -> CheckReport:
    """Runs the scenario at ``path`` and evaluates its expectations (passed or not). A malformed
    scenario, or one without expectations, raises ``ValueError`` naming the file, the field
    and the line."""
    report, table = check_scenario(str(path))
    data = json.loads(report)
    results = [
        CheckResult(
            name=r["name"],
            vehicle=r.get("vehicle"),
            kind=r["kind"],
            source=r.get("source"),
            measured=r["measured"],
            measured_text=r["measured_text"],
            expected=r["expected"],
            passed=r["passed"],
        )
        for r in data["results"]
    ]
    return CheckReport(scenario=data["scenario"], results=results, table=table)


def assert_scenario(path: Union[str, PathLike]) -> CheckReport:
    """:func:`check`, raising ``AssertionError`` with the table when a check fails."""
    report = check(path)
    if not report.passed:
        raise AssertionError("\n" + report.table)
    return report
