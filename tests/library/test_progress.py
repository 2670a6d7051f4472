"""Progress bars: automatic only when someone watches, totals that are real counts (issue 14 item 5)."""

import re

import control
import pytest

import lmirobust as lr
from lmirobust._progress import progress_enabled

P = control.ss([[0.5, 0.2], [0.0, 0.8]], [[1.0, 0.0, 1.0], [0.0, 1.0, 0.5]], [[1.0, 0.0], [0.0, 0.3], [1.0, 1.0]],
               [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [1.0, 0.1, 0.0]], 1.0)


def test_automatic_mode_is_off_in_pipes_and_can_be_forced(monkeypatch):
    monkeypatch.delenv("LMIROBUST_PROGRESS", raising=False)
    assert progress_enabled(None) is False            # pytest captures stderr: not a terminal
    assert progress_enabled(True) is True and progress_enabled(False) is False
    monkeypatch.setenv("LMIROBUST_PROGRESS", "1")
    assert progress_enabled(None) is True
    monkeypatch.setenv("LMIROBUST_PROGRESS", "0")
    assert progress_enabled(None) is False


def test_gamma_iteration_bar_counts_the_levels_it_tries(capsys):
    res = lr.hinf_syn(P, 1, 1, method="riccati", progress=True)
    err = capsys.readouterr().err
    counts = [tuple(map(int, m)) for m in re.findall(r"\| *(\d+)/(\d+) \[", err)]
    assert counts, err
    done, total = counts[-1]
    assert done == total == len(res.history) < 200             # not max_iter
    assert all(t < 200 for _, t in counts)


def test_silent_by_default_in_tests(capsys, monkeypatch):
    monkeypatch.delenv("LMIROBUST_PROGRESS", raising=False)
    lr.hinf_syn(P, 1, 1, method="riccati")
    assert "γ-iteration" not in capsys.readouterr().err
