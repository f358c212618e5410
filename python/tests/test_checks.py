"""Scenario checks from pytest: bevy_hydro.check and assert_scenario."""

import pytest

import bevy_hydro
from bevy_hydro import assert_scenario, check, scenario_path


def test_a_shipped_scenario_passes_and_reports_each_check():
    report = assert_scenario(scenario_path("rov_surge.ron"))
    assert report.passed
    [result] = report.results
    assert result.name == "terminal surge speed"
    assert result.kind == "analytic"
    assert abs(result.measured - 0.418218) < 1e-3 * 0.418218
    assert "test result: ok." in report.table


def _copy(tmp_path, name, old, new):
    text = scenario_path(name).read_text()
    vehicles = scenario_path(name).parent.parent / "vehicles"
    text = text.replace('"../vehicles/', f'"{vehicles}/')
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


def test_a_failing_check_raises_with_the_table(tmp_path):
    path = _copy(tmp_path, "rov_surge.ron", "Near(value: 0.418218,", "Near(value: 0.5,")
    report = check(path)
    assert not report.passed
    assert [f.name for f in report.failures] == ["terminal surge speed"]
    with pytest.raises(AssertionError) as failure:
        assert_scenario(path)
    message = str(failure.value)
    assert f"{path} :: terminal surge speed: measured 0.418217 m/s, expected 0.5 m/s ± 0.1 %" in message
    assert "test result: FAILED. 0 passed; 1 failed" in message


def test_a_bad_expectation_is_a_value_error_naming_field_and_line(tmp_path):
    path = _copy(tmp_path, "rov_surge.ron", 'column: "u"', 'column: "speed"')
    line = next(i for i, l in enumerate(path.read_text().splitlines(), 1) if '"speed"' in l)
    with pytest.raises(ValueError, match=rf"{path}:{line}: field `expect\[0\]\.of`: `speed` is not a telemetry column"):
        check(path)


def test_the_api_is_exported():
    for name in ("check", "assert_scenario", "CheckReport", "CheckResult"):
        assert name in bevy_hydro.__all__
