"""The environments' compiled entry points: the task's pieces (``envs/task.py``) for the single
environment, and the batch step of the vector environment, N vehicles in one call.

As in ``simulation/entry.py``, each is a cached wrapper that closes over the digest of the core's
sources, which puts it in the cache key: an edit to any piece recompiles them. The batch step runs the
units of ``envs/episodes.Vehicle.step`` (plant, monitor, noise, reference, observation, reward) in the
same order on each vehicle's rows, so it gives what N single environments give, bit for bit.
"""

import numpy as np

from ..disturbances import sources
from ..jit import cached_jit, core_digest
from ..layout import N_OBSERVABLE, ST_OK
from ..model import plants
from ..model.dynamics import rigid_body
from ..model.seed_plant import workspace
from ..references import reference
from ..simulation import monitor
from ..simulation.sensors import sense, sensed
from . import task as T


def _entries(compiled_from):
    @cached_jit
    def thrust_commands(action, task, f_cmd):
        """``task.thrust_commands``."""
        _ = compiled_from
        T.thrust_commands(action, task, f_cmd)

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
        delay,
        history,
        d,
        r,
        f,
        obs,
        k,
        reward,
        status,
    ):
        """One control period of every vehicle j with ``active[j]``: ``actions[j]`` (normalised, float32)
        on the rotors, the plant over dt, then the status, the measurement, the reference, the observation
        ``obs[j]`` and the reward ``reward[j]`` at ``k[j] + 1`` (``k`` advanced). ``codes``: the plant,
        reference and disturbance codes, and ``delay``, the sensors' delay in control periods, shared by all;
        the other arrays have one row per vehicle (``history[j]`` the sensors', ``sensors.sense``)."""
        _ = compiled_from
        plant_code, ref_code, dist_code = codes[0], codes[1], codes[2]
        f_cmd, u = np.zeros(4), np.zeros(4)
        preview = np.zeros((T.N_PREVIEW, 4, 3))
        scratch = np.zeros(N_OBSERVABLE)
        work = workspace()
        for j in range(actions.shape[0]):
            if not active[j]:
                continue
            T.thrust_commands(actions[j], task, f_cmd)
            plants.actuate(plant_code, ps[j], plant[j], f_cmd, f[j], u)
            plants.advance(
                plant_code,
                ps[j],
                plant[j],
                u,
                k[j] * dt,
                seeds[j],
                dt,
                nsub,
                rigid_body(plant[j]),
                dist_code,
                dist[j],
                sources(dist[j]),
                d[j],
                work,
            )
            plants.measure(plant_code, ps[j], meas[j])
            k[j] += 1
            t = k[j] * dt
            status[j] = monitor.state_status(meas[j])
            if sensed(noise[j], delay):
                sense(plant_code, meas[j], noise[j], seeds[j], k[j], delay, history[j], scratch, seen[j])
            else:
                seen[j, :] = meas[j]
            reference(ref_code, t, refp, r[j])
            for i in range(T.N_PREVIEW):
                reference(ref_code, t + (i + 1) * T.PREVIEW_STEP, refp, preview[i])
            T.observe(seen[j], r[j], preview, obs[j])
            reward[j] = T.reward(meas[j], r[j], f[j], task) if status[j] == ST_OK else -task[T.TK_PENALTY]

    return thrust_commands, observation, step_reward, step_batch


thrust_commands, observation, step_reward, step_batch = _entries(core_digest())
