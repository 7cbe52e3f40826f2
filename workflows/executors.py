"""Executors: where the episodes of a campaign fly. Local worker processes, or tasks on Ray.

An executor takes the episodes still to do and yields ``(stem, summary, trajectory)`` for each as it
finishes, in any order; only the driver (workflows/run.py) writes files, so what a run leaves on disk
does not depend on the executor. Every executor runs the same ``run_task``.

A controller FMU is native code in the worker's address space: if it kills its worker (a segfault,
an abort), the episode it was flying is recorded as a crash with reason ``controller_error: ...``
and the campaign goes on. Each local worker process flies one episode at a time and the driver
knows which, so a death names its episode; Ray tells which task's worker died. An FMU can also hang
inside an FMI call, where no Python signal handler runs, so the driver keeps the clock: an episode
not done ``episode_timeout_s`` (workflow key, default 300 s) after it was handed to a worker has its
worker killed (SIGKILL locally, ``ray.cancel(force=True)`` on Ray) and is recorded as
``controller_error: timeout: episode did not finish within N s``; a fresh worker takes the rest.
A worker that dies or hangs flying a built-in controller (fcs, teacher) is a plant or interpreter
fault, not a controller's: that stops the campaign, locally once the episodes in flight beside it
are done (finished episodes are kept; a rerun resumes). A single local worker with no FMU to fly
runs in the driver's own process: nothing to isolate, and no clock.

ray is imported only by the Ray executor (``pip install 'ftdt[ray]'``).
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import signal
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import asdict, dataclass
from multiprocessing.connection import wait as mp_wait

from plant.episode import ENVELOPE_METRICS, CaseSpec
from plant.errors import TrimError
from workflows.errors import UsageError, WorkflowError
from workflows.schema import ControllerSpec, Workflow, episode_stem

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
    case: CaseSpec | None = None
    """an explicit test case (``scenario`` is its id); None: the seeded case of ``scenario``"""

    @property
    def stem(self) -> str:
        return episode_stem(self.scenario, self.controller.id, self.seed)


TaskFn = Callable[[tuple[Task, Workflow]], Outcome]


def _spec(task: Task, wf: Workflow):
    from plant.episode import spec_from_seed

    if task.case is not None:
        return task.case
    return spec_from_seed(task.scenario, task.seed, steps=wf.steps, fault_time_s=wf.fault_time_s,
                          setpoint_time_s=wf.setpoint_time_s, gusts=wf.gusts, sensor_noise=wf.sensor_noise)


def run_task(args: tuple[Task, Workflow]) -> Outcome:
    """Fly one episode (in a worker). A controller that fails is recorded, never raised."""
    task, wf = args
    from plant.episode import run_episode
    from workflows.controllers import FmuController, make_builtin
    from workflows.schema import register_faults

    register_faults(wf)  # the workflow's own faults, in this worker too

    kind = task.controller.kind
    ctl = FmuController(task.fmu_path, task.controller.id) if kind == "fmu" else make_builtin(kind)
    ctl.name = task.controller.id
    try:
        res = run_episode(_spec(task, wf), ctl)
    except TrimError as e:
        if task.case is None:  # a seeded case starts inside the envelope: no trim there is a plant fault
            raise
        return no_trim_episode(task, wf, str(e))
    finally:
        ctl.close()
    return task.stem, res.summary(), res.trajectory


def _unflown(task: Task, wf: Workflow, ret: float | None, crashed: bool, reason: str | None, **extra) -> Outcome:
    """The record of an episode that flew no step (no tracking errors, no envelope, no trajectory)."""
    summary = {"scenario": task.scenario, "controller": task.controller.id, "seed": task.seed, **extra,
               "return": ret, "crashed": crashed, "crash_reason": reason, "steps": 0,
               "rms_h_ft": None, "rms_psi_deg": None, "rms_vt_fps": None,
               **dict.fromkeys(ENVELOPE_METRICS), "spec": asdict(_spec(task, wf))}
    return task.stem, summary, {}


def no_trim_episode(task: Task, wf: Workflow, why: str) -> Outcome:
    """The record of a case whose initial condition has no trim: not flown, and not a crash."""
    return _unflown(task, wf, None, False, None, status="no_trim", trim_error=why)


def lost_episode(task: Task, wf: Workflow, why: str) -> Outcome:
    """The record of an episode whose worker process died or was killed: a crash at step 0 (every step
    scores -1)."""
    return _unflown(task, wf, -float(wf.steps), True, f"controller_error: {why}")


def _died(task: Task, wf: Workflow, how: str) -> Outcome:
    if task.controller.kind != "fmu":
        raise WorkflowError(f"{task.stem}: the worker process died ({how}) flying the built-in "
                            f"{task.controller.kind!r} controller; finished episodes are kept, rerun to resume")
    # the recorded reason is the same for every executor (summaries must not depend on it); how, on stderr
    print(f"workflows: {task.stem}: worker process died ({how}); recorded as a controller error", file=sys.stderr)
    return lost_episode(task, wf, f"the worker process died while controller FMU {task.controller.id!r} "
                                  "flew this episode")


def _timed_out(task: Task, wf: Workflow) -> Outcome:
    """The record of an episode that did not finish within ``episode_timeout_s``; its worker is killed."""
    limit = f"{wf.episode_timeout_s:g} s"
    if task.controller.kind != "fmu":
        raise WorkflowError(f"{task.stem}: the episode did not finish within {limit} (episode_timeout_s) flying "
                            f"the built-in {task.controller.kind!r} controller; its worker process was killed; "
                            "finished episodes are kept, rerun to resume")
    print(f"workflows: {task.stem}: no result within {limit}; worker process killed; recorded as a controller error",
          file=sys.stderr)
    return lost_episode(task, wf, f"timeout: episode did not finish within {limit}")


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
        # pure Python and JSBSim: no native controller to isolate, so no process to spawn (and no deadline)
        for t in tasks:
            yield fn((t, wf))
        return
    ctx = mp.get_context("spawn")  # fork would copy the driver's JSBSim/FMU state into workers
    queue = deque(tasks)
    pool: list[_Worker] = []
    stop: WorkflowError | None = None  # a built-in controller's worker was lost: fly nothing new
    try:
        while True:
            busy = [w for w in pool if w.task is not None]
            if not busy and (stop or not queue):
                break
            while stop is None and len(pool) < min(workers, len(busy) + len(queue)):
                pool.append(_Worker(ctx, fn))  # the first ones, or replacements for killed ones
            for w in pool:
                if stop is None and queue and w.ready and w.task is None and w.fly(queue[0], wf):
                    queue.popleft()
            soonest = min((w.deadline for w in pool), default=math.inf)
            mp_wait([w.conn for w in pool] + [w.proc.sentinel for w in pool],
                    None if soonest == math.inf else max(0.0, soonest - time.monotonic()))
            for w in list(pool):
                msg = w.receive()
                if msg is None:
                    continue
                if msg[0] == "ready":
                    w.ready = True
                    continue
                task = w.task
                w.task, w.deadline = None, math.inf
                if msg[0] == "done":
                    yield msg[1]
                    continue
                if msg[0] == "raised":
                    msg[1].add_note(f"in the worker process flying {task.stem}:\n{msg[2]}")
                    raise msg[1]
                # "gone": the process died
                pool.remove(w)
                w.kill()
                if task is None:
                    if not w.ready:  # dying again in the replacement would loop for ever
                        raise WorkflowError(f"a worker process died while starting ({_exit(w.proc)})")
                    continue  # died idle: a replacement takes its place
                try:
                    yield _died(task, wf, _exit(w.proc))
                except WorkflowError as e:
                    stop = stop or e
            now = time.monotonic()
            for w in [w for w in pool if w.deadline <= now]:
                pool.remove(w)
                w.kill()
                try:
                    yield _timed_out(w.task, wf)
                except WorkflowError as e:
                    stop = stop or e
    finally:
        for w in pool:
            w.close()
    if stop is not None:  # raised once the episodes in flight with it are flown and kept
        raise stop


class _Worker:
    """One spawned process that flies one task at a time. Unlike a process pool, the driver knows which
    task each process flies and since when: a death names its episode, and a hung one can be killed."""

    def __init__(self, ctx, fn: TaskFn) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, fn), daemon=True)
        self.proc.start()
        child.close()  # the child's end lives in the child alone, so its death reads as EOF here
        self.ready = False
        self.task: Task | None = None
        self.deadline = math.inf
        """time.monotonic() by which the task's outcome is due"""

    def fly(self, task: Task, wf: Workflow) -> bool:
        """Hand ``task`` over and start its clock; False if the process is gone (``receive`` says so)."""
        try:
            self.conn.send((task, wf))
        except OSError:
            return False
        self.task, self.deadline = task, time.monotonic() + wf.episode_timeout_s
        return True

    def receive(self) -> tuple | None:
        """The worker's next message, ``("gone",)`` if its process died, None if there is nothing yet."""
        try:
            if self.conn.poll():
                return self.conn.recv()
        except (EOFError, OSError):
            return ("gone",)
        return None if self.proc.is_alive() else ("gone",)

    def kill(self) -> None:
        self.proc.kill()  # SIGKILL: a process hung inside an FMI call runs no Python signal handler
        self.proc.join()
        self.conn.close()

    def close(self) -> None:
        """Let an idle worker exit; kill a busy one, or one that does not exit."""
        if self.task is None:
            with suppress(OSError):
                self.conn.send(None)
            self.proc.join(timeout=5)
        self.kill()


def _worker_main(conn, fn: TaskFn) -> None:
    """A worker process: import the plant before any clock starts, say ready, then fly each task sent
    until None. Replies ``("done", outcome)`` or ``("raised", exception, traceback)``."""
    import plant.episode  # noqa: F401

    try:
        conn.send(("ready",))
        while (args := conn.recv()) is not None:
            try:
                reply = ("done", fn(args))
            except Exception as e:  # the driver raises it, as a process pool's result() would
                reply = ("raised", e, traceback.format_exc())
            try:
                conn.send(reply)
            except Exception as e:  # an outcome or an exception that does not pickle
                conn.send(("raised", WorkflowError(f"the worker's reply does not pickle: {e!r}"),
                           traceback.format_exc()))
    except (EOFError, BrokenPipeError, KeyboardInterrupt):
        pass  # the driver is gone or interrupted: nobody to reply to


def _exit(proc) -> str:
    code = proc.exitcode
    if code is not None and code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exit code {code}"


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


def _warm_up() -> int:
    import plant.episode  # noqa: F401
    import workflows.controllers  # noqa: F401

    return os.getpid()


def _execute_ray(tasks: list[Task], wf: Workflow, workers: int | None, address: str | None,
                 fn: TaskFn) -> Iterator[Outcome]:
    with ray_session(workers, address) as ray:
        remote = ray.remote(num_cpus=1, max_retries=0)(fn)  # a dead worker is recorded, not retried
        slots = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        # start the workers and import the plant before any clock runs (Ray reuses the processes),
        # so episode_timeout_s measures flying, as it does locally, not a cold worker's start
        warm = ray.remote(num_cpus=1, max_retries=0)(_warm_up)
        ray.get([warm.remote() for _ in range(slots)])
        queue = deque(tasks)
        in_flight: dict = {}  # ref: (task, time.monotonic() by which its outcome is due)
        try:
            while queue or in_flight:
                # no more tasks than slots, so each starts when submitted and its clock with it
                while queue and len(in_flight) < slots:
                    t = queue.popleft()
                    in_flight[remote.remote((t, wf))] = (t, time.monotonic() + wf.episode_timeout_s)
                soonest = min(due for _, due in in_flight.values())
                ready, _ = ray.wait(list(in_flight), num_returns=1,
                                    timeout=None if soonest == math.inf else max(0.0, soonest - time.monotonic()))
                for ref in ready:
                    t, _ = in_flight.pop(ref)
                    try:
                        outcome = ray.get(ref)
                    except ray.exceptions.WorkerCrashedError:
                        outcome = _died(t, wf, "Ray reported the worker crashed")
                    except ray.exceptions.RayTaskError as e:
                        raise e.as_instanceof_cause() from None
                    yield outcome
                now = time.monotonic()
                overdue = [ref for ref, (_, due) in in_flight.items() if due <= now]
                if overdue:  # one that finished meanwhile is taken by the next ray.wait
                    _, hung = ray.wait(overdue, num_returns=len(overdue), timeout=0)
                    for ref in hung:
                        t, _ = in_flight.pop(ref)
                        ray.cancel(ref, force=True)  # kills its worker process
                        yield _timed_out(t, wf)
        finally:
            for ref in in_flight:
                ray.cancel(ref, force=True)
