"""Tests of the study engine (:mod:`gpm.app.studies.execution`): identical rows on every backend,
resume after a kill, refusals, failures. The truth is an uninterrupted in-process run of the same
tasks, and the markers the worker leaves at every execution (what ran, how often, where)."""

from __future__ import annotations

import collections
import contextlib
import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from study_helpers import cpu_work, seeded_work, study_tasks

import gpm
from gpm.app.studies.errors import StudyError, StudyMismatchError, TaskError, WorkerCrashError
from gpm.app.studies.execution import run_study
from gpm.app.studies.progress import Progress
from gpm.app.studies.study_file import FORMAT
from gpm.app.studies.task import Task, derive_seed

HERE = Path(__file__).resolve().parent


def _records(path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """(header, records) of an output file, every line checked to be whole JSON."""
    data = path.read_bytes()
    assert data.endswith(b"\n")
    header, *records = (json.loads(line) for line in data.decode().splitlines())
    return header, records


def _canonical(records: list[dict[str, Any]]) -> list[str]:
    """Records without their timing, sorted by key (the file is in completion order)."""
    return sorted(json.dumps({k: v for k, v in r.items() if k != "seconds"}) for r in records)


def _markers(directory: Path) -> collections.Counter[str]:
    return collections.Counter(p.name.split(".")[0] for p in directory.iterdir())


# ------------------------------------------------------------------------------------- seeds
def test_derive_seed_is_the_spawned_child_whatever_the_count() -> None:
    for n in (4, 9):
        children = np.random.SeedSequence(2026).spawn(n)
        for i in range(4):
            want = int(children[i].generate_state(1, np.uint64)[0]) >> 1
            assert derive_seed(2026, i) == want
    assert len({derive_seed(0, i) for i in range(1000)}) == 1000
    assert all(0 <= derive_seed(7, i) < 2**63 for i in range(100))


def test_appended_tasks_leave_earlier_rows_unchanged() -> None:
    short = run_study(study_tasks(3), seeded_work, seed=5, workers=1, progress=None)
    longer = run_study(study_tasks(6), seeded_work, seed=5, workers=1, progress=None)
    assert longer[:3] == short
    assert [r["seed"] for r in longer] == [derive_seed(5, i) for i in range(6)]
    explicit = run_study([Task("a", seed=42)], seeded_work, seed=5, workers=1, progress=None)
    assert explicit[0]["seed"] == 42


# ------------------------------------------------------------------------------------ backends
def test_rows_are_identical_on_every_backend(tmp_path: Path, dask_client: Any) -> None:
    tasks = study_tasks(12, sleep=0.003, draws=4)
    runs = {
        "one": {"workers": 1},
        "two": {"workers": 2},
        "dask": {"scheduler": dask_client},
    }
    rows = {}
    files = {}
    for name, backend in runs.items():
        out = tmp_path / f"{name}.jsonl"
        rows[name] = run_study(tasks, seeded_work, seed=11, out=out, progress=None, **backend)
        files[name] = _records(out)
    text = {name: json.dumps(r) for name, r in rows.items()}
    assert text["one"] == text["two"] == text["dask"]
    assert [r["gain"] for r in rows["one"]] == [t.params["gain"] for t in tasks]  # task order
    headers = {name: {k: v for k, v in h.items() if k != "created"} for name, (h, _) in files.items()}
    assert headers["one"] == headers["two"] == headers["dask"]
    assert headers["one"] == {"format": FORMAT, "work": "study_helpers:seeded_work", "seed": 11}
    canonical = {name: _canonical(records) for name, (_, records) in files.items()}
    assert canonical["one"] == canonical["two"] == canonical["dask"]
    assert len(canonical["one"]) == len(tasks)


def test_rows_are_identical_on_a_dask_cluster_of_processes() -> None:
    distributed = pytest.importorskip("distributed")
    tasks = study_tasks(8, sleep=0.003)
    want = json.dumps(run_study(tasks, seeded_work, seed=3, workers=1, progress=None))
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster:
        by_address = run_study(tasks, seeded_work, seed=3, scheduler=cluster.scheduler_address, progress=None)
        by_cluster = run_study(tasks, seeded_work, seed=3, scheduler=cluster, progress=None)
    assert json.dumps(by_address) == json.dumps(by_cluster) == want


# -------------------------------------------------------------------------------------- resume
def test_rerun_resumes_and_appended_tasks_run_alone(tmp_path: Path) -> None:
    out, markers = tmp_path / "study.jsonl", tmp_path / "markers"
    markers.mkdir()
    first = run_study(study_tasks(5, markers=str(markers)), seeded_work, out=out, workers=2, progress=None)
    assert sum(_markers(markers).values()) == 5
    again = run_study(study_tasks(5, markers=str(markers)), seeded_work, out=out, workers=2, progress=None)
    assert again == first and sum(_markers(markers).values()) == 5  # nothing ran
    seen: list[Progress] = []
    more = run_study(
        study_tasks(8, markers=str(markers)), seeded_work, out=out, workers=2, progress=seen.append
    )
    assert more[:5] == first
    assert _markers(markers) == collections.Counter({f"t{i:03d}": 1 for i in range(8)})
    assert sorted(p.done for p in seen) == [6, 7, 8] and {p.resumed for p in seen} == {5}
    assert all(str(p).startswith(f"[{p.done}/8] t00") for p in seen)
    _, records = _records(out)
    assert sorted(r["key"] for r in records) == [f"t{i:03d}" for i in range(8)]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    return "\nState:\tZ" not in state  # a zombie has exited


def _group_alive(pgid: int) -> bool:
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                fields = p.joinpath("stat").read_text().rsplit(")", 1)[1].split()
            except OSError:  # gone meanwhile
                continue
            if fields[2] == str(pgid) and fields[0] != "Z":
                return True
    return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and kill -9")
def test_killed_study_resumes_without_recomputing(tmp_path: Path) -> None:
    out, markers = tmp_path / "study.jsonl", tmp_path / "markers"
    markers.mkdir()
    n, sleep = 32, 0.1
    cmd = [sys.executable, "-c", "import study_helpers; study_helpers.main()"]
    proc = subprocess.Popen(
        [*cmd, str(out), str(markers), str(n), str(sleep), "2"], cwd=HERE, start_new_session=True
    )

    def workers() -> set[int]:  # the processes that ran tasks, but the study's own (while they start)
        return {int(p.name.split(".")[1]) for p in markers.iterdir()} - {proc.pid}

    try:
        deadline = time.monotonic() + 30
        while not out.exists() or out.read_bytes().count(b"\n") < 1 + 6 or len(workers()) < 2:
            assert proc.poll() is None and time.monotonic() < deadline, "the study did not write rows"
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)  # the study process only: its workers must notice
        proc.wait(10)
        assert len(workers()) == 2
        deadline = time.monotonic() + 5
        while any(_alive(pid) for pid in workers()):
            assert time.monotonic() < deadline, "orphaned worker processes did not exit"
            time.sleep(0.05)
        while _group_alive(proc.pid):  # then the forkserver and resource tracker follow
            assert time.monotonic() < deadline, "the study left processes behind"
            time.sleep(0.05)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)

    lines = out.read_bytes().split(b"\n")
    written = [json.loads(line) for line in lines[1:] if line]  # whole lines; a torn one is at the end
    assert 6 <= len(written) < n
    before = _markers(markers)
    assert all(before[r["key"]] == 1 for r in written)

    tasks = study_tasks(n, sleep=sleep, markers=str(markers))
    resumed = run_study(tasks, seeded_work, seed=7, out=out, workers=2, progress=None)
    ran = _markers(markers) - before
    assert not ran.keys() & {r["key"] for r in written}  # finished tasks were not computed again
    assert ran == collections.Counter({t.key: 1 for t in tasks if t.key not in {r["key"] for r in written}})

    reference = run_study(tasks, seeded_work, seed=7, workers=2, progress=None)  # uninterrupted
    assert json.dumps(resumed) == json.dumps(reference)
    _, records = _records(out)
    assert sorted(r["key"] for r in records) == [t.key for t in tasks]


def test_torn_last_line_is_dropped(tmp_path: Path) -> None:
    out = tmp_path / "study.jsonl"
    tasks = study_tasks(4)
    want = run_study(tasks[:3], seeded_work, out=out, workers=1, progress=None)
    with out.open("ab") as f:
        f.write(b'{"key":"t003","index":3,"seed":12')  # killed in the middle of a write
    with pytest.warns(UserWarning, match="torn last line"):
        rows = run_study(tasks, seeded_work, out=out, workers=1, progress=None)
    assert rows[:3] == want
    assert len(_records(out)[1]) == 4


def test_a_study_killed_while_writing_its_header_starts_over(tmp_path: Path) -> None:
    out = tmp_path / "study.jsonl"
    out.write_bytes(b'{"format":"study/1","wo')  # the first line, torn
    with pytest.warns(UserWarning, match="torn last line"):
        rows = run_study(study_tasks(2), seeded_work, seed=4, out=out, workers=1, progress=None)
    assert rows == run_study(study_tasks(2), seeded_work, seed=4, workers=1, progress=None)
    header, records = _records(out)
    assert header["seed"] == 4 and len(records) == 2


# ------------------------------------------------------------------------------------ refusals
def test_another_study_on_the_same_file_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "study.jsonl"
    run_study(study_tasks(3), seeded_work, seed=1, out=out, workers=1, progress=None)
    content = out.read_bytes()
    with pytest.raises(StudyMismatchError, match=r"study\.jsonl holds another study.*seed=1.*seed=2") as info:
        run_study(study_tasks(3), seeded_work, seed=2, out=out, workers=1, progress=None)
    assert isinstance(info.value, gpm.GpmError) and info.value.path == out
    assert info.value.found["seed"] == 1 and info.value.wanted["seed"] == 2
    with pytest.raises(StudyMismatchError, match="cpu_work"):
        run_study([Task("t000", {"steps": 1})], cpu_work, seed=1, out=out, workers=1, progress=None)
    changed = [Task("t000", {"gain": 99.0}), *study_tasks(3)[1:]]
    with pytest.raises(StudyMismatchError, match=r"study\.jsonl: task 't000' is recorded with") as info:
        run_study(changed, seeded_work, seed=1, out=out, workers=1, progress=None)
    assert info.value.key == "t000" and info.value.wanted["params"] == {"gain": 99.0}
    reordered = study_tasks(3)[::-1]
    with pytest.raises(StudyMismatchError, match="reordered"):
        run_study(reordered, seeded_work, seed=1, out=out, workers=1, progress=None)
    assert out.read_bytes() == content  # refused before anything was written

    other = tmp_path / "notes.txt"
    other.write_text("not a study\n")
    with pytest.raises(StudyError, match=r"notes\.txt is not a study output file"):
        run_study(study_tasks(1), seeded_work, out=other, workers=1, progress=None)
    assert other.read_text() == "not a study\n"


def test_a_file_in_use_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "study.jsonl"
    run_study(study_tasks(1), seeded_work, out=out, workers=1, progress=None)
    with out.open("rb") as f:
        fcntl.flock(f, fcntl.LOCK_EX)  # as another run holds it
        with pytest.raises(StudyError, match="being written by another run"):
            run_study(study_tasks(2), seeded_work, out=out, workers=1, progress=None)


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(gpm.InputError, match="duplicate task key 't000'"):
        run_study([*study_tasks(2), Task("t000")], seeded_work, progress=None)
    with pytest.raises(gpm.InputError, match="top-level function"):
        run_study(study_tasks(1), lambda t: {}, progress=None)
    with pytest.raises(gpm.InputError, match="params are not plain JSON"):
        Task("x", {"a": np.zeros(2)})
    with pytest.raises(gpm.InputError, match="seed"):
        Task("x", seed=-1)
    with pytest.raises(gpm.InputError, match="not both"):
        run_study(study_tasks(1), seeded_work, workers=2, scheduler="tcp://127.0.0.1:1", progress=None)


# ------------------------------------------------------------------------------------ failures
def test_a_failing_task_stops_the_study_and_is_named(tmp_path: Path) -> None:
    out = tmp_path / "study.jsonl"
    tasks = study_tasks(6, sleep=0.01)
    bad = [*tasks[:2], Task("t002", {**tasks[2].params, "fail": True}), *tasks[3:]]
    with pytest.raises(TaskError, match=r"task 't002' \(index 2\) failed: RuntimeError: task t002") as info:
        run_study(bad, seeded_work, out=out, workers=2, progress=None)
    assert info.value.key == "t002" and "seeded_work" in info.value.worker_traceback
    recorded = {r["key"] for r in _records(out)[1]}
    assert "t002" not in recorded and {"t000", "t001"} <= recorded
    fixed = run_study(tasks, seeded_work, out=out, workers=2, progress=None)  # the failed task is retried
    assert fixed == run_study(tasks, seeded_work, workers=1, progress=None)

    with pytest.raises(TaskError, match="t002") as info:
        run_study(bad, seeded_work, workers=1, progress=None)
    assert isinstance(info.value.__cause__, RuntimeError)  # in-process: the exception itself


def test_a_failing_task_on_dask_is_named(tmp_path: Path, dask_client: Any) -> None:
    out = tmp_path / "study.jsonl"
    tasks = study_tasks(4, sleep=0.01)
    bad = [*tasks[:3], Task("t003", {**tasks[3].params, "fail": True})]
    with pytest.raises(TaskError, match=r"task 't003' \(index 3\) failed: RuntimeError") as info:
        run_study(bad, seeded_work, out=out, scheduler=dask_client, progress=None)
    assert "seeded_work" in info.value.worker_traceback
    assert "t003" not in {r["key"] for r in _records(out)[1]}
    assert run_study(tasks, seeded_work, out=out, scheduler=dask_client, progress=None) == run_study(
        tasks, seeded_work, workers=1, progress=None
    )


def test_a_row_that_is_not_json_is_the_tasks_error() -> None:
    with pytest.raises(TaskError, match="not plain JSON"):
        run_study([Task("nan")], nan_work, workers=1, progress=None)
    with pytest.raises(TaskError, match="not plain JSON"):
        run_study([Task("nan"), Task("nan2")], nan_work, workers=2, progress=None)


def nan_work(task: Task) -> dict[str, Any]:
    return {"x": float("nan")}


def test_a_worker_crash_stops_the_study_and_keeps_the_file(tmp_path: Path) -> None:
    out = tmp_path / "study.jsonl"
    tasks = [*study_tasks(3, sleep=0.01), Task("boom", {"crash": True, "sleep": 0.01})]
    with pytest.raises(WorkerCrashError, match=r"worker process died.*boom") as info:
        run_study(tasks, seeded_work, out=out, workers=2, progress=None)
    assert "boom" in info.value.keys
    header, records = _records(out)
    assert header["format"] == FORMAT and "boom" not in {r["key"] for r in records}


def test_missing_dask_is_named_with_the_install_command(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(gpm.DependencyError, match=r'pip install "gpm\[dask\]"') as info:
        run_study(study_tasks(2), seeded_work, scheduler="tcp://127.0.0.1:8786", progress=None)
    assert isinstance(info.value, ImportError)
    assert (info.value.package, info.value.extra) == ("dask", "dask")


def test_an_unreachable_scheduler_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("distributed")
    from gpm.app.studies import dask_backend

    monkeypatch.setattr(dask_backend, "CONNECT_TIMEOUT", 1.0)
    with pytest.raises(StudyError, match=r"cannot reach the Dask scheduler 'tcp://127\.0\.0\.1:9'"):
        run_study(study_tasks(1), seeded_work, scheduler="tcp://127.0.0.1:9", progress=None)
