"""Executors: where the episodes of a campaign fly. Local worker processes, or tasks on Ray.

An executor takes the episodes still to do and yields ``(stem, summary, trajectory)`` for each as it
finishes, in any order; only the driver (workflows/run.py) writes files, so what a run leaves on disk
does not depend on the executor. Every executor runs the same ``run_task``.

A controller FMU is native code in the worker's address space: if it kills its worker (a segfault,
an abort), the episode it was flying is recorded as a crash with reason ``controller_error: ...``
and the campaign goes on. Locally that takes isolating the culprit: the episodes in flight when a
worker died are flown again one by one, each alone in a fresh process, and the one whose process
dies again is the one recorded. Ray tells which task's worker died. A worker that dies flying the
built-in FCS is a plant or interpreter fault, not a controller's: that stops the campaign
(finished episodes are kept; a rerun resumes).

ray is imported only by the Ray executor (``pip install 'ftdt[ray]'``).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import asdict, dataclass

from workflows.errors import UsageError, WorkflowError
from workflows.schema import ControllerSpec, Workflow

EXECUTORS = ("local", "ray")
RAY_REQUIREMENT = "ray==2.60.0"

Outcome = tuple[str, dict, dict]
"""(episode stem, episode summary as in EpisodeResult.summary(), trajectory columns)"""


@dataclass(frozen=True)
class Task:
    scenario: str
    controller: ControllerSpec
    fmu_path: str | None
    """the FMU, resolved to an absolute path (the same path must exist on every Ray node)"""
    seed: int

    @property
    def stem(self) -> str:
        return f"{self.scenario}__{self.controller.id}__seed{self.seed:05d}"


TaskFn = Callable[[tuple[Task, Workflow]], Outcome]


def _spec(task: Task, wf: Workflow):
    from workflows.episode import spec_from_seed

    return spec_from_seed(task.scenario, task.seed, steps=wf.steps, fault_time_s=wf.fault_time_s,
                          setpoint_time_s=wf.setpoint_time_s, gusts=wf.gusts, sensor_noise=wf.sensor_noise)


def run_task(args: tuple[Task, Workflow]) -> Outcome:
    """Fly one episode (in a worker). A controller that fails is recorded, never raised."""
    task, wf = args
    from workflows.controllers import FmuController, make_builtin
    from workflows.episode import run_episode

    kind = task.controller.kind
    ctl = FmuController(task.fmu_path, task.controller.id) if kind == "fmu" else make_builtin(kind)
    ctl.name = task.controller.id
    try:
        res = run_episode(_spec(task, wf), ctl)
    finally:
        ctl.close()
    return task.stem, res.summary(), res.trajectory


def lost_episode(task: Task, wf: Workflow, why: str) -> Outcome:
    """The record of an episode whose worker process died: a crash at step 0 (every step scores -1)."""
    summary = {"scenario": task.scenario, "controller": task.controller.id, "seed": task.seed,
               "return": -float(wf.steps), "crashed": True, "crash_reason": f"controller_error: {why}", "steps": 0,
               "rms_h_ft": None, "rms_psi_deg": None, "rms_vt_fps": None, "spec": asdict(_spec(task, wf))}
    return task.stem, summary, {}


def _died(task: Task, wf: Workflow, how: str) -> Outcome:
    if task.controller.kind != "fmu":
        raise WorkflowError(f"{task.stem}: the worker process died ({how}) flying the built-in "
                            f"{task.controller.kind!r} controller; finished episodes are kept, rerun to resume")
    # the recorded reason is the same for every executor (summaries must not depend on it); how, on stderr
    print(f"workflows: {task.stem}: worker process died ({how}); recorded as a controller error", file=sys.stderr)
    return lost_episode(task, wf, f"the worker process died while controller FMU {task.controller.id!r} "
                                  "flew this episode")


def execute(tasks: Iterable[Task], wf: Workflow, *, executor: str = "local", workers: int | None = None,
            address: str | None = None, fn: TaskFn = run_task) -> Iterator[Outcome]:
    """Fly ``tasks``; yield each outcome as it finishes. ``workers`` defaults to all cores."""
    tasks = list(tasks)
    if not tasks:
        return iter(())
    if executor == "local":
        return _execute_local(tasks, wf, workers or os.cpu_count() or 1, fn)
    if executor == "ray":
        return _execute_ray(tasks, wf, workers, address, fn)
    raise UsageError(f"--executor {executor!r}: unknown executor (use one of {', '.join(EXECUTORS)})")


# --------------------------------------------------------------------------------- local processes


def _execute_local(tasks: list[Task], wf: Workflow, workers: int, fn: TaskFn) -> Iterator[Outcome]:
    workers = max(1, min(workers, len(tasks)))
    if workers == 1 and all(t.controller.kind != "fmu" for t in tasks):
        # pure Python and JSBSim: no native controller to isolate, so no process to spawn
        for t in tasks:
            yield fn((t, wf))
        return
    ctx = mp.get_context("spawn")  # fork would copy the driver's JSBSim/FMU state into workers
    queue = deque(tasks)
    while queue:
        suspects: list[Task] = []
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
        in_flight: dict[Future, Task] = {}
        try:
            while queue or in_flight:
                # at most one task per worker in flight, so a dead worker's suspects are few
                try:
                    while queue and len(in_flight) < workers:
                        in_flight[pool.submit(fn, (queue[0], wf))] = queue[0]
                        queue.popleft()
                except BrokenProcessPool:
                    if not in_flight:  # a worker died idle: a fresh pool takes the queue
                        break
                done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
                for f in done:
                    t = in_flight.pop(f)
                    try:
                        outcome = f.result()
                    except BrokenProcessPool:
                        suspects.append(t)
                        continue
                    yield outcome
                if suspects:  # the pool is gone: everything still in flight is a suspect too
                    suspects += in_flight.values()
                    in_flight.clear()
                    break
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        for t in suspects:
            yield from _isolated(t, wf, fn, ctx)


def _isolated(task: Task, wf: Workflow, fn: TaskFn, ctx) -> Iterator[Outcome]:
    with ProcessPoolExecutor(max_workers=1, mp_context=ctx) as solo:
        try:
            outcome = solo.submit(fn, (task, wf)).result()
        except BrokenProcessPool:
            outcome = _died(task, wf, "killed by a signal or an abort, also when flown alone")
    yield outcome


# --------------------------------------------------------------------------------- Ray


def import_ray():
    """The ray module, or UsageError saying how to install it."""
    try:
        import ray
    except ImportError as e:
        raise UsageError(f"--executor ray needs ray: pip install 'ftdt[ray]' (or {RAY_REQUIREMENT}); {e}") from None
    return ray


@contextmanager
def ray_session(workers: int | None = None, address: str | None = None) -> Iterator[object]:
    """Connect to the cluster at ``address``, or start a local Ray with ``workers`` CPUs (default: all
    cores); shut it down on leaving, also on error or KeyboardInterrupt. An already initialized Ray
    (the caller's own ``ray.init()``) is used as it is and left running."""
    ray = import_ray()
    if ray.is_initialized():
        yield ray
        return
    try:
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=workers or os.cpu_count() or 1, include_dashboard=False)
    except ConnectionError as e:
        raise UsageError(f"--address {address!r}: no Ray cluster there: {e}") from None
    try:
        yield ray
    finally:
        ray.shutdown()


def _execute_ray(tasks: list[Task], wf: Workflow, workers: int | None, address: str | None,
                 fn: TaskFn) -> Iterator[Outcome]:
    with ray_session(workers, address) as ray:
        remote = ray.remote(num_cpus=1, max_retries=0)(fn)  # a dead worker is recorded, not retried
        slots = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        queue = deque(tasks)
        in_flight: dict = {}
        try:
            while queue or in_flight:
                while queue and len(in_flight) < 2 * slots:  # one queued behind each running task
                    t = queue.popleft()
                    in_flight[remote.remote((t, wf))] = t
                ready, _ = ray.wait(list(in_flight), num_returns=1)
                for ref in ready:
                    t = in_flight.pop(ref)
                    try:
                        outcome = ray.get(ref)
                    except ray.exceptions.WorkerCrashedError:
                        outcome = _died(t, wf, "Ray reported the worker crashed")
                    except ray.exceptions.RayTaskError as e:
                        raise e.as_instanceof_cause() from None
                    yield outcome
        finally:
            for ref in in_flight:
                ray.cancel(ref, force=True)
