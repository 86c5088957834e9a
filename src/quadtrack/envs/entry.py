"""The environments' compiled entry points: the task's pieces (``envs/task.py``) for the single
environment, and the batch step of the vector environment, N vehicles in one call.

As in ``simulation/entry.py``, each is a cached wrapper that closes over the digest of the core's
sources, which puts it in the cache key: an edit to any piece recompiles them. The batch step runs the
step of ``simulation/step.py`` as ``envs/episodes.Vehicle.step`` does (act, perceive, then observation
and reward) on each vehicle's rows, so it gives what N single environments give, bit for bit.
"""

import numpy as np

from ..core.jit import cached_jit, core_digest
from ..core.layout import N_DIAG, N_OBSERVABLE, ST_OK
from ..model.plants import workspace
from ..scenario.references import reference
from ..simulation import step
from . import task as T


def _task(compiled_from) -> tuple:
    """The task's pieces; ``compiled_from`` (the core's digest) in their closure keys their cache."""

    @cached_jit
    def commands(action, task, seen, z, f_cmd):
        """``task.commands``."""
        _ = compiled_from
        T.commands(action, task, seen, z, T.firmware_workspace(), f_cmd)

    @cached_jit
    def observation(seen, r, preview, out):
        """``task.observe``."""
        _ = compiled_from
        T.observe(seen, r, preview, out)

    @cached_jit
    def step_reward(meas, r, f, task):
        """``task.reward``."""
        _ = compiled_from
        return T.reward(meas, r, f, task)

    return commands, observation, step_reward


def _batch(compiled_from):
    """The vector environment's batch step; ``compiled_from`` (the core's digest) keys its cache."""

    @cached_jit
    def step_batch(
        codes,
        plant,
        dist,
        refp,
        noise,
        seeds,
        task,
        dt,
        nsub,
        active,
        actions,
        ps,
        meas,
        seen,
        history,
        d,
        r,
        f,
        z,
        obs,
        k,
        reward,
        status,
    ):
        """One control period of every vehicle j with ``active[j]``: ``actions[j]`` (normalised, float32;
        ``task.commands``, with its firmware's integrals ``z[j]``) and the plant over dt (``step.act``,
        unjudged), then the status, the sensed measurement and the reference (``step.perceive``), the
        observation ``obs[j]`` and the reward ``reward[j]`` at ``k[j] + 1`` (``k`` advanced). ``codes``: the
        plant, reference and disturbance codes shared by all; the other arrays have one row per vehicle
        (``history[j]`` the sensors')."""
        _ = compiled_from
        f_cmd, u, scratch, work = np.zeros(4), np.zeros(4), np.zeros(N_OBSERVABLE), workspace()
        fw_work = T.firmware_workspace()
        preview = np.zeros((T.N_PREVIEW, 4, 3))
        idle, diag = step.unjudged(), np.full(N_DIAG, np.nan)
        for j in range(actions.shape[0]):
            if not active[j]:
                continue
            w = step.world(codes[0], codes[1], codes[2], plant[j], refp, dist[j], noise[j], seeds[j], dt, nsub)
            v = step.Vehicle(ps[j], meas[j], seen[j], history[j], scratch, f[j], u, d[j], work)
            T.commands(actions[j], task, seen[j], z[j], fw_work, f_cmd)
            moved = step.act(w, v, idle, k[j], k[j] + 1, r[j], f_cmd, diag, ST_OK)
            k[j] += 1
            status[j] = step.perceive(w, v, k[j], r[j]) if moved == ST_OK else moved
            if not w.with_sensors:
                seen[j, :] = meas[j]
            t = k[j] * dt
            for i in range(T.N_PREVIEW):
                reference(codes[1], t + (i + 1) * T.PREVIEW_STEP, refp, preview[i])
            T.observe(seen[j], r[j], preview, obs[j])
            reward[j] = T.reward(meas[j], r[j], f[j], task) if status[j] == ST_OK else -task[T.TK_PENALTY]

    return step_batch


commands, observation, step_reward = _task(core_digest())
step_batch = _batch(core_digest())
