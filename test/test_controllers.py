# Copyright 2026 formation_control developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The control laws: the paper's measured failure, Phi decreasing, bounds, chained agents."""
from formation_control.core import dynamics, params, potentials
from formation_control.sim.simulator import Simulation
import numpy as np
import pytest


def potential_along(sim):
    """Phi (eq. 8) at every control sample of ``sim``, every pair within R sensed."""
    cfg, goals = sim.cfg, sim.goals
    n = len(goals)
    d = goals[:, None, :2] - goals[None, :, :2]
    s_goal = 0.5 * np.sum(d * d, axis=-1)
    np.fill_diagonal(s_goal, np.inf)
    q_f = np.column_stack([goals, np.zeros(n)])
    values = []
    for k in range(sim.steps + 1):
        q = sim.loop.model.configuration(sim.loop.state)
        adj = np.linalg.norm(q[:, None, :2] - q[None, :, :2], axis=-1) <= cfg.sensing_radius
        values.append(potentials.total_potential(q, q_f, s_goal, cfg.bump, adj))
        sim.step(k)
    return np.array(values)


@pytest.mark.parametrize('seed', [0, 3])
def test_paper_law_never_increases_phi(seed):
    """
    dPhi/dt <= 0 (math S4.1).

    Sampled at 200 Hz; at 50 Hz the hold makes V chatter where a robot stops and Phi rises by
    ~1e-6 relative, which is the sampled-data error, not the law.
    """
    sim = Simulation(params.validate({'controller': 'paper', 'seed': seed, 'duration': 20,
                                      'rate_hz': 200}))
    phi = potential_along(sim)
    assert phi[-1] < 0.5 * phi[0]
    assert np.max(np.diff(phi)) <= 1e-9 * phi[0]


def test_paper_law_drives_straight_lines_and_misses_the_goals():
    """With phi0 = 0, omega = -c tanh(phi) keeps phi = 0: headings never change (math S4.1)."""
    sim = Simulation(params.validate({'controller': 'paper', 'duration': 30}))
    start = sim.loop.poses.copy()
    for k in range(sim.steps + 1):
        sim.step(k)
    end = sim.loop.poses
    np.testing.assert_array_equal(end[:, 2], start[:, 2])
    np.testing.assert_array_equal(sim.loop.steering, 0.0)
    # each robot stays on its initial heading line
    lateral = (-np.sin(start[:, 2]) * (end[:, 0] - start[:, 0])
               + np.cos(start[:, 2]) * (end[:, 1] - start[:, 1]))
    np.testing.assert_allclose(lateral, 0.0, atol=1e-9)
    summary = sim.summary()
    assert not summary['converged']
    assert summary['max_position_error'] > 0.5
    assert summary['collisions'] == 0


def run(overrides):
    sim = Simulation(params.validate(overrides))
    for k in range(sim.steps + 1):
        sim.step(k)
    return sim


@pytest.mark.parametrize('controller', ['paper', 'chained', 'pose'])
def test_every_law_keeps_its_inputs_bounded(controller):
    s = run({'controller': controller, 'duration': 20}).summary()
    assert s['max_abs_v'] <= 2.0 + 1e-12 and s['max_abs_omega'] <= 2.0 + 1e-12
    assert s['collisions'] == 0


def test_chained_law_on_the_car_clamps_and_counts():
    s = run({'controller': 'chained', 'duration': 20, 'seed': 1}).summary()
    assert s['clamped_inputs'] > 0          # V reaches the singularity |th~| = pi/2 and is clamped
    assert s['max_abs_v'] == pytest.approx(2.0)


@pytest.mark.parametrize('n', [3, 4, 6])
def test_chained_agents_decrease_phi_and_stay_apart(n):
    """
    Section 3: n-state chained agents (eq. 9) under eq. (20).

    At every sample the instantaneous dPhi/dt = Omega . z' (Omega the
    gradient in z, eq. 21) is <= 0, and Phi falls.
    """
    sim = Simulation(params.validate({'model': 'chained', 'controller': 'chained',
                                      'chain_states': n, 'duration': 20}))
    goals, bump = sim.goals, sim.cfg.bump
    z_goal = np.zeros((len(goals), n))
    z_goal[:, 0], z_goal[:, -1] = goals[:, 0], goals[:, 1]
    # the law's potential: the collision term with s_f from the goals (S2.1), as it senses
    g = goals[:, None, :2] - goals[None, :, :2]
    s_f = 0.5 * np.sum(g * g, axis=-1)
    np.fill_diagonal(s_f, np.inf)
    values, rates = [], []
    for k in range(sim.steps + 1):
        z = sim.loop.state.copy()
        xy = np.column_stack([z[:, 0], z[:, -1]])
        d = xy[:, None] - xy[None]
        s = 0.5 * np.sum(d * d, axis=-1)
        np.fill_diagonal(s, 1.0)
        beta = potentials.collision(s, s_f, *bump)
        beta_prime = potentials.collision_derivative(s, s_f, *bump)
        np.fill_diagonal(beta, 0.0)
        np.fill_diagonal(beta_prime, 0.0)
        values.append(0.5 * np.sum((z - z_goal) ** 2) + 0.5 * np.sum(beta))
        grad = z - z_goal
        force = np.sum(beta_prime[..., None] * d, axis=1)
        grad[:, 0] += force[:, 0]
        grad[:, -1] += force[:, 1]
        _, _, _, u = sim.step(k)
        # the law is eq. (20) on the gradient of this potential, exactly
        c = sim.cfg.gain_c
        drive = grad[:, 0] + np.sum(grad[:, 2:] * z[:, 1:-1], axis=1)
        np.testing.assert_allclose(u, np.column_stack([-c * np.tanh(drive),
                                                       -c * np.tanh(grad[:, 1])]), atol=1e-9)
        rates.append(np.sum(grad * dynamics.chained(z, u)))
    assert values[-1] < 0.2 * values[0]
    assert max(rates) <= 1e-9
    summary = sim.summary()
    assert summary['collisions'] == 0 and summary['max_abs_v'] <= 2.0
