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

"""
`formation-launch`: the team as separate OS processes.

One agent per robot (or agent groups) plus the supervisor, on loopback-only discovery in a
private ROS domain.

    formation-launch --num-robots 8 --seed 0 --duration 60 --out run_out

It checks the whole configuration before it starts anything and prints a live progress
line. An agent that dies is reported at once (the others keep running, and the run is a
failure) or, with --restart, started again from its last recorded pose. Every child is
stopped on completion, on Ctrl-C / SIGTERM and when the supervisor dies. The exit status
is 0 if the team converged without collision and lost no agent, or if the stop was
requested; 1 otherwise; 2 for a bad configuration.
"""
import argparse
import os
import signal
import sys
import time

from .processes import (agent_command, intruder_command, ProcessGroup, ros_params_file,
                        supervisor_command, world_command)
from .report import agents_line, finish, progress_line, read_json, supervisor_finished
from .ros_env import private_domain_env, shipped_config
from .team_layout import (agent_units, check_discovery, robot_subset, scenario_overrides,
                          world_mode, WORLDS)
from ..stop_request import STOP_SIGNALS
from ...arg_parser import add_formation_path, numbers, OneLineParser
from ...core import param_tables, params
from ...core.param_tables import WORLD_TABLE

SUPERVISOR_SLACK = 60.0


def parser():
    p = OneLineParser(prog='formation-launch', description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--num-robots', type=int, help='number of robots N (default 8)')
    p.add_argument('--seed', type=int, help='seed of the initial poses (default 0)')
    p.add_argument('--duration', type=float, help='run length [s] after the goals go out: the '
                   'longest the run lasts')
    p.add_argument('--settle-time', type=float, metavar='S',
                   help='end the run once every robot has held its goal for S s (default 0: '
                        'run the whole duration)')
    p.add_argument('--out', default='run_out', help='run folder (default run_out)')
    p.add_argument('--config', help='YAML parameter file (config/formation.yaml format)')
    p.add_argument('--controller', choices=param_tables.CONTROLLER_CHOICES,
                   help='control law (default pose; seed: the old name of paper)')
    p.add_argument('--rate-hz', type=float, help='control rate [Hz] (default 50)')
    p.add_argument('--plant', choices=param_tables.PLANTS,
                   help='internal: each agent drives its own bicycle (default); external: a '
                        'world node (formation-world) simulates the cars behind odom / '
                        'cmd_vel and publishes /clock, every node on use_sim_time')
    p.add_argument('--world', choices=WORLDS, default='kinematic',
                   help='with --plant external: kinematic: formation-world simulates the cars '
                        "and owns /clock (default); bullet: the same with pybullet's racecar "
                        '(pip install ".[physics]"); none: the robots of your own drivers '
                        '(odom out, cmd_vel in), every node on wall time unless --use-sim-time')
    p.add_argument('--use-sim-time', action='store_true',
                   help='with --world none: every node on /clock (your simulator publishes it)')
    p.add_argument('--map', help='nav2 map YAML of static obstacles (e.g. config/maps/'
                   'pillars.yaml): the supervisor publishes it on /map, the agents drive round')
    p.add_argument('--intruder', type=numbers('--intruder'), metavar='X0,Y0,HEADING,SPEED[,R]',
                   help='start formation-intruder (with the supervisor): a robot that ignores '
                        'the team on a line (or a circle of turn radius R); agents sense it')
    add_formation_path(p, 'when the centre sets off [s] after the goals go out (default 15: '
                       'the team first docks at its first slots)')
    p.add_argument('--lockstep', action='store_true',
                   help='with --plant external: the world steps only once every robot sent its '
                        'command for the step; two runs of one seed write identical records')
    p.add_argument('--command-latency', type=float, default=0.0, metavar='S',
                   help='with --plant external: the world applies each command S s late')
    p.add_argument('--odom-noise', default='0,0', metavar='M,RAD',
                   help="with --plant external: standard deviations of the odometry's "
                        'position [m] and yaw [rad] noise (seeded by --seed)')
    p.add_argument('--realtime-factor', type=float, default=1.0, metavar='F',
                   help='with --plant external: simulated seconds per wall second (default 1; '
                        'in lockstep at most this)')
    p.add_argument('--agents-per-process', type=int, default=1, metavar='K',
                   help='K agent nodes per process on one executor (default 1)')
    p.add_argument('--shm', action='store_true',
                   help='shared-memory-only Fast DDS (config/fastdds_shm.xml) instead of '
                        'LOCALHOST discovery: for more than ~30 processes')
    p.add_argument('--restart', action='store_true',
                   help='restart an agent that dies, from its last recorded pose')
    p.add_argument('--robots', metavar='A:B', default='',
                   help='start only the agents of robots A..B-1 here (default: all); the '
                        'others run elsewhere (README, "Running on several computers")')
    host = p.add_mutually_exclusive_group()
    host.add_argument('--no-supervisor', action='store_true',
                      help='start no supervisor here (it runs elsewhere): the agents run '
                           'until Ctrl-C / SIGTERM')
    host.add_argument('--supervisor-only', action='store_true',
                      help='start only the supervisor, which waits for the whole team')
    return p


def world_parameters(args, cfg):
    """Return the world node's parameters from the options; a bad one is a ConfigError."""
    try:
        position, yaw = (float(v) for v in args.odom_noise.split(','))
    except ValueError:
        raise params.ConfigError(f'--odom-noise {args.odom_noise!r} is invalid: allowed M,RAD, '
                                 'two numbers') from None
    table = {p.name: p for p in WORLD_TABLE}
    given = {'realtime_factor': args.realtime_factor, 'command_latency': args.command_latency,
             'odom_noise_position': position, 'odom_noise_yaw': yaw, 'noise_seed': cfg.seed,
             'engine': 'bullet' if args.world == 'bullet' else 'kinematic'}
    return {name: table[name].check(value) for name, value in given.items()}


class Interrupted(Exception):
    """A stop signal; the launcher passes the same signal on to its children."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise_interrupted(signum, frame):
    raise Interrupted(signum)


def _already_stopping(signum, frame):
    print(f'\nformation-launch: {signal.Signals(signum).name}: already stopping, finishing '
          'the records', file=sys.stderr, flush=True)


class Deadline:
    """
    When a run has overrun: its duration at ``slowdown`` wall s per simulated s, plus slack.

    In lockstep the simulated time runs as fast as the machine steps it, so the deadline
    also moves on with every advance of the run's time t: a run slower than real time is
    cut only once its t stood still for ``slack`` wall seconds.
    """

    def __init__(self, duration, slowdown, slack, lockstep, now):
        self.end = now + duration * slowdown + slack
        self.slack, self.lockstep, self.t = slack, lockstep, 0.0

    def passed(self, now, t=None):
        """Tell whether the run overran by wall time ``now``, its time ``t`` (None: unknown)."""
        if self.lockstep and t is not None and t > self.t:
            self.t, self.end = t, max(self.end, now + self.slack)
        return now > self.end


def _stop_the_team(processes, handled):
    """
    Stop every child but the supervisor, now: its verdict is out (summary.json).

    The supervisor still merges its bag and draws the figures; with the team stopped they
    have the machine to themselves. The stopped children are ``handled``: not lost.
    """
    team = sorted(set(processes.children) - {'supervisor'} - handled)
    handled.update(team)
    processes.stop(team)


def supervise(processes, folder, cfg, params_file, units, restart, slowdown=1.0):
    """
    Wait for the supervisor to finish (without one here: for a stop, or every agent gone).

    Once its verdict is written the rest of the team is stopped (_stop_the_team). An agent
    process that dies is reported at once and, with ``restart``, started again from
    its robots' last recorded poses; a world that dies ends the run. ``slowdown``: wall
    seconds per simulated second. Returns (reason, lost agent processes).
    """
    tty = sys.stdout.isatty()
    last_print = 0.0
    here = 'supervisor' in processes.children
    deadline = Deadline(cfg.duration, slowdown, SUPERVISOR_SLACK + 60.0, cfg.lockstep,
                        time.monotonic())
    lost, handled = [], set()
    while True:
        dead = processes.dead()
        if 'supervisor' in dead:
            return ('finished' if supervisor_finished(dead['supervisor'], folder)
                    else 'supervisor failed'), lost
        if here and os.path.exists(os.path.join(folder, 'summary.json')) and \
                not handled.issuperset(set(processes.children) - {'supervisor'}):
            _stop_the_team(processes, handled)
            continue
        if 'world' in dead and 'world' not in handled:
            return f"world failed (exit status {dead['world']})", lost
        if not here and len(lost) == len(units):
            return 'every agent exited', lost
        status = read_json(os.path.join(folder, 'status.json'))
        for name in sorted(set(dead) - handled - {'supervisor', 'world', 'intruder'}):
            handled.add(name)
            ids = units[name]
            print(f'\nformation-launch: {name} exited with status {dead[name]}: '
                  f"robot{'s' if len(ids) > 1 else ''} {', '.join(map(str, ids))} lost",
                  file=sys.stderr, flush=True)
            poses = [(status or {}).get('poses', [None] * cfg.num_robots)[i] for i in ids]
            if restart and None not in poses:
                print(f'formation-launch: restarting {name} from its last recorded poses',
                      file=sys.stderr, flush=True)
                processes.start(name, agent_command(params_file, folder, ids, poses))
                handled.discard(name)
            else:
                lost.append(name)
        if here and deadline.passed(time.monotonic(), (status or {}).get('t')):
            return 'timed out', lost
        now = time.monotonic()
        if tty or now - last_print >= (5.0 if here else 60.0):
            line = progress_line(status) if here else agents_line(units, lost)
            print(('\r' + line + '   ') if tty else line, end='' if tty else '\n', flush=True)
            last_print = now
        time.sleep(0.1)


def main(argv=None):
    args = parser().parse_args(argv)
    # imported once the arguments parse: --help answers without loading scipy and rosbags
    from ..records.run_records import fresh_folder
    from ...control.loop import ControlLoop, refuse_unreachable
    from ...core import formation_path, formations, occupancy_map, scenario
    overrides = scenario_overrides(num_robots=args.num_robots, seed=args.seed,
                                   duration=args.duration, settle_time=args.settle_time,
                                   controller=args.controller,
                                   rate_hz=args.rate_hz, plant=args.plant,
                                   lockstep=True if args.lockstep else None,
                                   map=os.path.abspath(args.map) if args.map else None,
                                   intruder=args.intruder, intruders=1 if args.intruder else None,
                                   formation_path=args.formation_path,
                                   formation_speed=args.formation_speed,
                                   formation_start=args.formation_start)
    try:
        cfg = params.load(args.config, overrides)
        if cfg.model != 'car':
            raise params.ConfigError(f"parameter 'model' = {cfg.model!r} is invalid for the "
                                     'distributed system: allowed car')
        poses = scenario.from_config(cfg)
        goals = formations.make(cfg)
        formation_path.of_config(cfg, goals)        # a path some slot cannot follow: refused
        if cfg.map:     # a bad map, or a goal it leaves no room at: refused before any start
            loop = ControlLoop(cfg, poses, obstacles=occupancy_map.of_config(cfg))
            refuse_unreachable(cfg, loop.set_goals(goals))
        robots = robot_subset('--robots', args.robots, cfg.num_robots)
        if args.supervisor_only and args.robots:
            raise params.ConfigError('--robots is invalid with --supervisor-only: allowed one '
                                     'of them')
        units = ({} if args.supervisor_only
                 else agent_units(cfg.num_robots, args.agents_per_process, robots))
        check_discovery(cfg.num_robots, args.agents_per_process, args.shm)
        external = cfg.plant == 'external'
        world = world_parameters(args, cfg) if external else {}
        with_world, sim_time = world_mode(cfg, args.world, args.use_sim_time)
        with_world = with_world and not args.no_supervisor    # it goes with the supervisor
    except params.ConfigError as exc:
        print(f'formation-launch: error: {exc}', file=sys.stderr)
        return 2
    folder = fresh_folder(args.out)
    log_dir = os.path.join(folder, 'logs')
    os.makedirs(log_dir, exist_ok=True)
    params_file = os.path.join(folder, 'params.yaml')
    ros_params_file(params_file, cfg.values, sim_time=sim_time)
    env = private_domain_env(domain=os.environ.get('ROS_DOMAIN_ID') or None,
                             shm_profile=shipped_config('fastdds_shm.xml') if args.shm else None)
    transport = 'shared memory only' if args.shm else 'LOCALHOST discovery'
    processes = ProcessGroup(env, log_dir)
    old = {s: signal.signal(s, _raise_interrupted) for s in STOP_SIGNALS}
    start = time.monotonic()
    reason, lost, sig = 'stop requested (before the start)', [], signal.SIGINT
    try:
        agents = sum(map(len, units.values()))
        print(f'formation-launch: {agents} of {cfg.num_robots} agents in {len(units)} '
              f"processes{'' if args.no_supervisor else ' + supervisor'}"
              f"{' + world' if with_world else ''}, ROS_DOMAIN_ID="
              f"{env['ROS_DOMAIN_ID']}, {transport}, records in {folder}", flush=True)
        if with_world:
            processes.start('world', world_command(params_file, world))
        if not args.no_supervisor:
            processes.start('supervisor', supervisor_command(params_file, folder))
            if cfg.intruder:
                processes.start('intruder', intruder_command(params_file))
        for name, ids in units.items():
            processes.start(name, agent_command(params_file, folder, ids, poses[ids]))
        reason, lost = supervise(processes, folder, cfg, params_file, units, args.restart,
                                 1.0 / args.realtime_factor if with_world else 1.0)
    except Interrupted as exc:
        reason, lost, sig = f'stop requested ({exc})', [], exc.signum
    finally:
        for s in old:
            signal.signal(s, _already_stopping)
    try:
        return finish(processes, reason, lost, folder, cfg, log_dir, start, sig)
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


if __name__ == '__main__':
    sys.exit(main())
