"""The sweep runner (sim/sweep.py): results written as tasks finish, an interrupted sweep resumes
where it stopped, and the same sweep runs on local processes and on a Dask cluster."""

import json

import pytest

from alpha69.sim.studies.sweep import SweepError, load_results, run_sweep

CALLS = []


def square(x):
    return {"x": x, "y": x * x}


def flaky(x):
    if x == 3:
        raise ValueError("three")
    CALLS.append(x)
    return x * 10


def counted(x):
    CALLS.append(x)
    return x * 10


def test_local_processes_give_every_result_in_task_order(tmp_path):
    tasks = [(f"t{i}", i) for i in range(6)]
    out = tmp_path / "r.jsonl"
    res = run_sweep(tasks, square, out, workers=2)
    assert list(res) == [k for k, _ in tasks]
    assert [r["y"] for r in res.values()] == [i * i for i in range(6)]
    lines = out.read_text().splitlines()
    assert sorted(json.loads(l)["key"] for l in lines) == sorted(k for k, _ in tasks)


def test_an_interrupted_sweep_keeps_its_work_and_resumes(tmp_path):
    out = tmp_path / "r.jsonl"
    tasks = [(f"k{i}", i) for i in range(5)]
    CALLS.clear()
    with pytest.raises(SweepError, match="k3"):
        run_sweep(tasks, flaky, out, workers=1)
    assert set(load_results(out)) == {"k0", "k1", "k2"}
    with open(out, "a") as f:                   # killed while writing a line
        f.write('{"key": "k4", "res')
    CALLS.clear()
    res = run_sweep(tasks, counted, out, workers=1)
    assert CALLS == [3, 4]                      # only what was not finished
    assert [res[k] for k, _ in tasks] == [0, 10, 20, 30, 40]
    assert set(load_results(out)) == {f"k{i}" for i in range(5)}


def test_duplicate_keys_are_refused(tmp_path):
    with pytest.raises(ValueError):
        run_sweep([("a", 1), ("a", 2)], square, tmp_path / "r.jsonl", workers=1)


def test_the_same_sweep_on_a_dask_cluster(tmp_path):
    import distributed
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        tasks = [(f"t{i}", i) for i in range(4)]
        res = run_sweep(tasks, square, tmp_path / "d.jsonl", scheduler=cluster.scheduler_address)
        assert [r["y"] for r in res.values()] == [0, 1, 4, 9]
        again = run_sweep(tasks + [("t9", 9)], square, tmp_path / "d.jsonl",
                          scheduler=cluster.scheduler_address)
        assert again["t9"]["y"] == 81 and len(load_results(tmp_path / "d.jsonl")) == 5
