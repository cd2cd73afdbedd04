"""README's `springnet fit` examples are real runs: the lines it shows are what the command prints (issue 17:
the example output had gone stale — stop reason, best start). Only the wall time and the output folder
differ between runs and machines; they are masked."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from springnet.cli import main

REPO = Path(__file__).resolve().parents[2]


def readme_output(command: str) -> list:
    """The lines README shows after ``$ command`` (up to the end of the code block)."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    m = re.search(rf"^\$ {re.escape(command)}\n(.*?)^```", text, flags=re.M | re.S)
    assert m, f"README shows no output of `{command}`"
    return m.group(1).splitlines()


def masked(lines) -> list:
    """Wall times ('0.391 s', '68.5 s') and the folder of the 'wrote' line are what differs between runs."""
    out = []
    for line in lines:
        line = re.sub(r", [0-9.]+ s(;|$)", r", <wall time> s\1", line)
        line = re.sub(r"^wrote \S+ \(", "wrote <folder> (", line)
        out.append(line)
    return out


def run(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(REPO)
    args = command.split()[1:] + ["--out", str(tmp_path / "out"), "-q"]
    status = main(args)
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return captured.out.splitlines()


def test_readme_sls_fit_output_is_what_the_command_prints(tmp_path, monkeypatch, capsys):
    command = "springnet fit examples/fit/sls.yaml --plot"
    assert masked(run(command, tmp_path, monkeypatch, capsys)) == masked(readme_output(command))


@pytest.mark.slow
def test_readme_afm_fit_output_is_what_the_command_prints(tmp_path, monkeypatch, capsys):
    """The AFM example (about a minute of tapping runs in two worker processes)."""
    command = "springnet fit examples/fit/kv_afm.yaml --plot --workers 2"
    assert masked(run(command, tmp_path, monkeypatch, capsys)) == masked(readme_output(command))


@pytest.mark.slow
def test_readme_force_curve_fit_output_is_what_the_command_prints(tmp_path, monkeypatch, capsys):
    """The force-curve example (85 ramps, about 30 s of CPU)."""
    command = "springnet fit examples/fit/sls_ramp.yaml --plot"
    assert masked(run(command, tmp_path, monkeypatch, capsys)) == masked(readme_output(command))
