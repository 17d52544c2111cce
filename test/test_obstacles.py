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

"""The `pose` law among a map's obstacles: routes, docking beside a wall, refusals (math S4.5)."""
import subprocess
import sys

from builtin_interfaces.msg import Time
from formation_control.core import params
from formation_control.core.occupancy_map import OccupancyMap
from formation_control.ros.supervisor.markers import obstacle_marker
from formation_control.ros.wire import map_from_message, map_message
from formation_control.sim import simulator
from geometry_msgs.msg import Pose2D
from nav_msgs.msg import OccupancyGrid
import numpy as np
from PIL import Image
import pytest
from ros_harness import agent, Probe, stop
import yaml

PILLARS = 'config/maps/pillars.yaml'


def wall_map_file(tmp_path):
    """Write a 12 x 12 m map from (-6, -6) at 5 cm, a 4 m wall from (-2, 1.9) to (2, 2.1)."""
    image = np.full((240, 240), 254, dtype=np.uint8)
    y = 6.0 - (np.arange(240) + 0.5) * 0.05                      # row centres, top first
    x = -6.0 + (np.arange(240) + 0.5) * 0.05
    rows, cols = (np.abs(y - 2.0) <= 0.1), (np.abs(x) <= 2.0)
    image[np.ix_(rows, cols)] = 0
    Image.fromarray(image).save(tmp_path / 'wall.pgm')
    meta = {'image': 'wall.pgm', 'resolution': 0.05, 'origin': [-6.0, -6.0, 0.0],
            'occupied_thresh': 0.65, 'free_thresh': 0.196, 'negate': 0}
    (tmp_path / 'wall.yaml').write_text(yaml.safe_dump(meta))
    return str(tmp_path / 'wall.yaml')


def door_map_file(tmp_path):
    """Write a 16 x 12 m map from (-8, -6) at 5 cm: a wall along x = 0, one 2.2 m door at y = 0."""
    x = -8.0 + (np.arange(320) + 0.5) * 0.05
    y = 6.0 - (np.arange(240) + 0.5) * 0.05                      # row centres, top first
    gx, gy = np.meshgrid(x, y)
    image = np.where((np.abs(gx) <= 0.1) & (np.abs(gy) >= 1.1), 0, 254).astype(np.uint8)
    Image.fromarray(image).save(tmp_path / 'door.pgm')
    meta = {'image': 'door.pgm', 'resolution': 0.05, 'origin': [-8.0, -6.0, 0.0],
            'occupied_thresh': 0.65, 'free_thresh': 0.196, 'negate': 0}
    (tmp_path / 'door.yaml').write_text(yaml.safe_dump(meta))
    return str(tmp_path / 'door.yaml')


def two_robots(map_file, goal, start, duration=40.0):
    """Robot 0 from ``start`` to ``goal``; robot 1 parked far off at its own goal."""
    return params.validate({'map': map_file, 'duration': duration, 'num_robots': 2,
                            'formation': 'poses', 'formation_poses': [*goal, -5.0, -5.0, 0.0],
                            'initial_poses': [*start, -5.0, -5.0, 0.0]})


def test_a_robot_docks_beside_a_wall_after_driving_round_it(tmp_path):
    """The goal lies behind the wall from the start, 1.2 m from it, heading along it."""
    cfg = two_robots(wall_map_file(tmp_path), goal=(1.0, 3.3, np.pi), start=(0.0, 0.0, 0.0))
    summary = simulator.run(cfg)
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['min_obstacle_clearance'] >= 0.5


def test_two_cars_head_on_through_one_door_pass_in_turn_and_dock(tmp_path):
    """
    Each starts on the other's goal, 5 m either side of the door: their paths share it.

    The higher id yields to the lower one near it (the tie-break every robot computes from
    what it senses), then drives through. DOCK is taken only where the car and its docking
    path ahead keep their clearance: entered at the door, 0.56 m from a post, the weak pull
    of DOCK stalled against the barrier, and the car yielded and docked again till its
    switches ran out.
    """
    cfg = params.validate({'map': door_map_file(tmp_path), 'duration': 40.0, 'num_robots': 2,
                           'formation': 'poses',
                           'formation_poses': [5.0, 0.0, 0.0, -5.0, 0.0, np.pi],
                           'initial_poses': [-5.0, 0.0, 0.0, 5.0, 0.0, np.pi]})
    sim = simulator.Simulation(cfg)
    for k in range(sim.steps + 1):
        sim.step(k)
    summary = sim.summary()
    assert summary['converged'] and summary['collisions'] == 0, summary
    assert summary['obstacle_contacts'] == 0
    assert (1, 'YIELD') in [(e[1], e[3]) for e in sim.loop.law.events]


def test_the_pillars_scenario_converges_clear_of_every_obstacle():
    summary = simulator.run(params.validate({'map': PILLARS, 'duration': 90.0}))
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['min_obstacle_clearance'] > 0.1 and summary['obstacle_contacts'] == 0


def test_the_obstacle_barrier_alone_holds_a_car_off_the_wall_its_path_runs_into(tmp_path):
    """
    The law's obstacle barrier (M15) does its job where neither plan nor filter does.

    The goal straight behind the wall; the law plans blind to the map (the shortest car path,
    through the wall) and the safety filter is off: the barrier holds the car 0.48 m off the
    wall; zeroed, the car drives through it.
    """
    cfg = two_robots(wall_map_file(tmp_path), goal=(0.0, 4.0, np.pi / 2),
                     start=(0.0, 0.0, np.pi / 2), duration=15.0)
    sim = simulator.Simulation(params.validate({'safety_filter': 'off'}, cfg))
    sim.loop.law.stretches.planner = None              # plans ignore the map
    for k in range(sim.steps + 1):
        sim.step(k)
    assert not sim.metrics.obstacle.contacts[0] and sim.metrics.obstacle.least[0] > 0.4
    assert sim.loop.poses[0, 1] < 1.9                  # held short of the wall


def test_a_law_blind_to_the_map_is_held_at_the_obstacles():
    """The same run with the map given to the safety filter only: some robots never arrive."""
    sim = simulator.Simulation(params.validate({'map': PILLARS, 'duration': 90.0}))
    sim.loop.law.use_map(None)                    # the law blind to the map, the filter not
    sim.loop.set_goals(sim.goals)
    for k in range(sim.steps):
        sim.step(k)
    assert sim.metrics.obstacle.least[0] > 0.1 and not sim.metrics.obstacle.contacts[0]
    assert np.hypot(*(sim.loop.poses[:, :2] - sim.goals[:, :2]).T).max() > 1.0


@pytest.mark.parametrize('goal, needle', [
    ((3.54, 3.54, 0.0), "robot 0's goal (3.54, 3.54, 0.00) is 0.00 m from an obstacle"),
    ((0.0, 6.8, 0.0), 'closer than bump_a (1 m)'),
])
def test_a_goal_the_map_leaves_no_room_at_is_refused_at_start(goal, needle):
    cfg = two_robots(PILLARS, goal=goal, start=(0.0, 0.0, 0.0))
    with pytest.raises(params.ConfigError, match=needle.replace('(', r'\(').replace(')', r'\)')):
        simulator.Simulation(cfg)


def test_formation_sim_refuses_it_with_one_line_and_exit_2(tmp_path):
    config = tmp_path / 'goals.yaml'
    config.write_text(yaml.safe_dump({'num_robots': 2, 'formation': 'poses',
                                      'formation_poses': [3.54, 3.54, 0.0, -5.0, -5.0, 0.0]}))
    out = tmp_path / 'run'
    run = subprocess.run([sys.executable, '-m', 'formation_control.sim.cli', '--map', PILLARS,
                          '--config', str(config), '--out', str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "robot 0's goal" in lines[0] and PILLARS in lines[0], lines
    assert not out.exists()


def wall_map():
    """Return a 0.2 m x 4 m wall across x = 4 m (y from -2 to 2 m) in a 12 m x 8 m map."""
    x = -2.0 + (np.arange(240) + 0.5) * 0.05
    y = 4.0 - (np.arange(160) + 0.5) * 0.05                      # rows from the top
    gx, gy = np.meshgrid(x, y)
    return OccupancyMap((np.abs(gx - 4.0) <= 0.1) & (np.abs(gy) <= 2.0), 0.05, (-2.0, -4.0))


def test_a_map_that_comes_after_the_goal_drops_the_shortest_path_through_the_wall():
    """
    A map that arrives half a second along the shortest car path, straight at the wall.

    An agent can hear its map topic after its goal. STAGE drops the path and routes round
    the wall; kept, the path held the car 0.5 m from the wall for good (the agent test
    below, on a machine where the map came 0.45 s after the goal).
    """
    cfg = params.validate({'num_robots': 2, 'initial_poses': [0.0, 0.0, 0.0, -1.5, -3.5, 0.0],
                           'formation': 'poses',      # robot 1 starts on its goal, far off
                           'formation_poses': [8.0, 0.0, 0.0, -1.5, -3.5, 0.0],
                           'duration': 30.0})
    sim = simulator.Simulation(cfg)
    for k in range(25):
        sim.step(k)
    assert sim.loop.law.stretches.tracking[0]
    sim.loop.set_obstacles(wall_map())
    for k in range(25, sim.steps + 1):
        sim.step(k)
    assert sim.loop.poses[0, 0] > 5.0, sim.loop.poses
    assert sim.summary()['converged'] and sim.summary()['collisions'] == 0


@pytest.mark.ros
def test_an_agent_that_starts_late_takes_the_map_from_its_topic_and_drives_round_it(ros_env):
    """/map is latched: an agent started after it was published still gets it."""
    wall = wall_map()
    probe = Probe(ros_env)
    try:
        probe.publisher('/map', OccupancyGrid, latched=True).publish(map_message(wall, Time()))
        probe.record('/robot_0/pose')
        probe.wait_for(lambda: False, 1.0)                      # the map is out before the agent
        proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0])
        try:
            assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20)
            probe.publisher('/robot_0/goal', latched=True).publish(Pose2D(x=8.0, y=0.0))
            past = probe.wait_for(lambda: probe.messages('/robot_0/pose')[-1][1].x > 5.0, 60)
        finally:
            stop(proc)
        text = proc.stdout.read()
        poses = np.array([[m.x, m.y] for _, m in probe.messages('/robot_0/pose')])
    finally:
        probe.close()
    assert 'map from /map: 240 x 160 cells' in text, text[-2000:]
    assert past, 'it did not get past the wall'
    assert wall.clearance(poses).min() > 0.3


def test_the_map_message_round_trip_and_its_marker():
    m = OccupancyMap.load(PILLARS)
    msg = map_message(m, Time())
    assert (msg.header.frame_id, msg.info.width, msg.info.height) == ('map', 480, 480)
    assert msg.data[0] == 0 and max(msg.data) == 100       # row 0 is the bottom row
    back = map_from_message(msg)
    assert (back.obstacle == m.obstacle).all() and np.allclose(back.origin, m.origin)
    msg.info.origin.orientation.z, msg.info.origin.orientation.w = 0.38, 0.92
    with pytest.raises(params.ConfigError, match='allowed no rotation'):
        map_from_message(msg)
    msg.info.origin.orientation.z, msg.info.origin.orientation.w = 0.0, 1.0
    msg.info.width = 7
    with pytest.raises(params.ConfigError, match='230400 cells for 7 x 480'):
        map_from_message(msg)
    cubes = np.array([[p.x, p.y] for p in obstacle_marker(m, Time()).points])
    assert len(cubes) == m.obstacle.sum() and (m.clearance(cubes) == 0.0).all()


def test_a_map_run_with_an_intruder_draws_its_clearance_and_an_animation(tmp_path):
    from formation_control.sim import animation, cli
    code = cli.main(['--map', PILLARS, '--intruder=-10,0,0,1', '--duration', '6', '--animate',
                     '--out', str(tmp_path)])
    assert code == 0
    assert (tmp_path / 'fig5_obstacle_clearance.png').stat().st_size > 0
    movie = next(tmp_path.glob('run.*'))
    assert movie.suffix in ('.gif', '.mp4')
    assert frame_count(movie) == len(animation.frames(np.arange(0.0, 6.01, 0.02)))
    two_samples_a_frame = animation.frames(np.arange(0.0, 1.01, 0.1))      # 0.2 s of run a frame
    np.testing.assert_array_equal(two_samples_a_frame, [0, 2, 4, 6, 8, 10])


def frame_count(movie):
    """Return the frames of a GIF (Pillow) or an MP4 (ffprobe, which comes with ffmpeg)."""
    if movie.suffix == '.gif':
        with Image.open(movie) as gif:
            return gif.n_frames
    import shutil
    import subprocess
    probe = shutil.which('ffprobe')
    assert probe, 'an MP4 was written (ffmpeg) but ffprobe, which counts its frames, is missing'
    out = subprocess.run([probe, '-v', 'error', '-count_frames', '-select_streams', 'v:0',
                          '-show_entries', 'stream=nb_read_frames', '-of', 'csv=p=0',
                          str(movie)], capture_output=True, text=True, timeout=60, check=True)
    return int(out.stdout.strip())
