"""The one task loop of the dataset runner and the paper study (cmsim.engine.worker_pool.run_tasks)."""

from cmsim.engine.worker_pool import run_tasks

JOBS = [(0, (2, 10)), (1, (3, 4)), (2, (5, 3))]  # pow: 2^10, 3^4, 5^3


def test_one_worker_runs_the_tasks_here_in_order_without_warming_up():
    results, warmed = [], []
    run_tasks(1, pow, JOBS, results.append, describe=str, warm_up=lambda: warmed.append(True))
    assert results == [1024, 81, 125]
    assert warmed == []


def test_one_task_runs_here_whatever_the_workers():
    results, warmed = [], []
    run_tasks(8, pow, JOBS[:1], results.append, describe=str, warm_up=lambda: warmed.append(True))
    assert results == [1024]
    assert warmed == []


def test_workers_run_every_task_once_after_one_warm_up_in_the_driver():
    results, warmed = [], []
    run_tasks(2, pow, JOBS, results.append, describe=str, warm_up=lambda: warmed.append(True))
    assert sorted(results) == [81, 125, 1024]
    assert warmed == [True]
