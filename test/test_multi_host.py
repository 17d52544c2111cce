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
A team over several hosts: network namespaces joined by a bridge, with partitions.

Each host runs formation-launch for its part of the team (the supervisor alone, robots 0-3,
robots 4-7), discovering the others over the bridge (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET,
UDPv4 only: shared memory would bypass the network). Nothing reaches beyond the test's own
namespaces.
"""
import json
import os
import subprocess
import time

import executables
import netns
import pytest

pytestmark = [pytest.mark.ros,
              pytest.mark.skipif(bool(netns.available()), reason=netns.available() or 'ok')]

HOSTS = {'sup': ['--supervisor-only'], 'a': ['--robots', '0:4', '--no-supervisor'],
         'b': ['--robots', '4:8', '--no-supervisor']}


@pytest.fixture
def network(tmp_path):
    prefix = f'fc{os.getpid() % 10000}'
    with netns.Network(list(HOSTS), prefix) as net:
        yield net
    listed = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout
    assert prefix not in listed, 'a namespace was left behind'


def subnet_env(ros_env):
    """Return each host's environment for discovery by multicast over the subnet."""
    env = dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
               FASTDDS_BUILTIN_TRANSPORTS='UDPv4')
    return {name: env for name in HOSTS}


def static_peers_env(ros_env, net):
    """Return each host's environment for unicast discovery of the others (ROS_STATIC_PEERS)."""
    return {name: dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                       FASTDDS_BUILTIN_TRANSPORTS='UDPv4',
                       ROS_STATIC_PEERS=';'.join(net.address(h) for h in HOSTS if h != name))
            for name in HOSTS}


def start_team(net, envs, tmp_path, duration):
    procs = {}
    for name, args in HOSTS.items():
        extra = ['--duration', str(duration)] if name == 'sup' else []
        argv = [executables.command('formation-launch'), *args, *extra, '--out',
                str(tmp_path / name)]
        procs[name] = net.start(name, argv, envs[name], tmp_path / f'{name}.log')
    return procs


def status(tmp_path):
    try:
        return json.loads((tmp_path / 'sup' / 'status.json').read_text())
    except (OSError, ValueError):
        return None


def wait_for(predicate, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    return None


def finish(procs, tmp_path):
    """Wait for the supervisor's launcher, stop the agents' launchers; return the summary."""
    assert procs['sup'].wait(240) == 0, (tmp_path / 'sup.log').read_text()[-2000:]
    for name in ('a', 'b'):
        assert procs[name].poll() is None, f'the launcher of host {name} ended on its own'
        procs[name].send_signal(2)
        assert procs[name].wait(30) == 0, (tmp_path / f'{name}.log').read_text()[-2000:]
    return json.loads((tmp_path / 'sup' / 'summary.json').read_text())


def test_hosts_reach_only_each_other(network):
    in_the_machine = subprocess.run(['ip', '-o', 'link', 'show'], capture_output=True,
                                    text=True, check=True).stdout
    assert network.prefix not in in_the_machine     # no veth of the test's in the real world
    for name in HOSTS:
        assert sorted(network.links(name)) == ['eth0', 'lo']
        assert 'default' not in network.routes(name)
    assert sorted(network.links('bridge')) == sorted(
        ['lo', 'br0'] + [f'{network.prefix}b{k}' for k in range(len(HOSTS))])


@pytest.mark.parametrize('discovery', ['subnet', 'static peers'])
def test_the_paper_scenario_over_three_hosts(network, ros_env, tmp_path, discovery):
    """
    Supervisor + 2 x 4 agents on three hosts: converges, no robot silent for lost_after.

    No bound on t_conv: agents on a loaded machine tick late and drive each input longer (up
    to the hold horizon), so the hybrid law's path and its t_conv move either way with the
    machine's speed, not with the network: against the simulator's 11.38 s, 13.31 and
    14.10 s (subnet) and 19.21 s (static peers) in full suites on a machine ~15 % slower than
    the ones where it stayed within 1.2x. A network that stalls the team shows as a robot
    lost (0.5 s of silence) or a team that does not converge in the 40 s.
    """
    if discovery == 'static peers':
        network.without_multicast()
        envs = static_peers_env(ros_env, network)
    else:
        envs = subnet_env(ros_env)
    procs = start_team(network, envs, tmp_path, 40)
    summary = finish(procs, tmp_path)
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['lost_events'] == []
    assert (tmp_path / 'sup' / 'bag' / 'metadata.yaml').exists()     # records complete


def partition(network, tmp_path, host, at=5.0, seconds=5.0):
    """Cut ``host``'s link at run time ``at`` for ``seconds``; return when the loss showed."""
    assert wait_for(lambda: (status(tmp_path) or {}).get('t', 0) >= at
                    and status(tmp_path)['started'], 90)
    network.cut(host)
    cut = time.monotonic()
    shown = wait_for(lambda: (status(tmp_path) or {}).get('lost') and time.monotonic() - cut,
                     seconds)
    time.sleep(max(0.0, seconds - (time.monotonic() - cut)))
    network.cut(host, up=True)
    return shown


def test_a_five_second_partition_of_an_agent_host(network, ros_env, tmp_path):
    procs = start_team(network, subnet_env(ros_env), tmp_path, 90)
    shown = partition(network, tmp_path, 'b')
    # lost_after (0.5 s) + its watch (0.1 s): 0.57 s measured idle; slack for a loaded machine
    assert shown is not None and shown < 3.0
    summary = finish(procs, tmp_path)
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['lost_robots'] == []
    events = summary['lost_events']
    assert sorted({e[1] for e in events if e[2] == 'lost'}) == [4, 5, 6, 7]
    assert sum(e[2] == 'back' for e in events) == 4
    assert 'robots 4, 5, 6, 7 went silent and all came back' in (tmp_path / 'sup.log').read_text()


def test_a_five_second_partition_of_the_supervisor_host(network, ros_env, tmp_path):
    """The agents keep driving on their latched goals; the supervisor records the gap."""
    procs = start_team(network, subnet_env(ros_env), tmp_path, 40)
    partition(network, tmp_path, 'sup')
    summary = finish(procs, tmp_path)
    assert summary['converged'] and summary['collisions'] == 0
    lost = sorted({e[1] for e in summary['lost_events'] if e[2] == 'lost'})
    assert lost == list(range(8)) and summary['lost_robots'] == []


def test_ten_percent_packet_loss_on_an_agent_host_link(network, ros_env, tmp_path):
    """Lose 10 % of host b's packets (netem), if the kernel can; else skip, saying why."""
    tried = subprocess.run(['ip', 'netns', 'exec', network.hosts['b'], 'tc', 'qdisc', 'add',
                            'dev', 'eth0', 'root', 'netem', 'loss', '10%'],
                           capture_output=True, text=True)
    if tried.returncode != 0:
        pytest.skip(f'the kernel has no netem qdisc ({tried.stderr.strip()}): packet loss '
                    'is covered by the in-process loss harness (docs/reliability.md)')
    summary = finish(start_team(network, subnet_env(ros_env), tmp_path, 60), tmp_path)
    assert summary['converged'] and summary['collisions'] == 0
