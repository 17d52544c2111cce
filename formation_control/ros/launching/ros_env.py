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

"""Environment for every process the project starts: loopback-only discovery, private domain."""
import os
import random
import socket
import sys

DISCOVERY = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
DOMAIN_RANGE = (1, 101)     # ROS_DOMAIN_ID values Fast DDS maps to distinct ports


def _domain_is_free(domain):
    """Tell whether a domain's participant-0 discovery port (7400 + 250 d + 10) is free here."""
    port = 7400 + 250 * domain + 10
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            sock.bind(('127.0.0.1', port))
        except OSError:
            return False
    return True


def free_domain(rng=random):
    """Return a ROS_DOMAIN_ID that no participant on this machine is using now."""
    candidates = list(range(*DOMAIN_RANGE))
    rng.shuffle(candidates)
    for domain in candidates:
        if _domain_is_free(domain):
            return domain
    raise RuntimeError('no free ROS_DOMAIN_ID in 1..100')


def private_domain_env(base=None, domain=None, shm_profile=None):
    """
    Return a copy of ``base`` (os.environ) with LOCALHOST discovery and a free domain.

    A discovery range ``base`` sets itself (SUBNET for a team on several computers, or OFF
    with ROS_STATIC_PEERS) is kept; without one, LOCALHOST. With ``shm_profile`` (a Fast
    DDS XML file), shared memory only instead (math S7).
    """
    env = dict(os.environ if base is None else base)
    for name, value in DISCOVERY.items():
        env.setdefault(name, value)
    env['ROS_DOMAIN_ID'] = str(free_domain() if domain is None else domain)
    if shm_profile:
        env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SYSTEM_DEFAULT'
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = shm_profile
    return env


def shipped_config(name):
    """Path of config/<name>: in a colcon install, a pip install, or the source tree."""
    candidates = [os.path.join(sys.prefix, 'share', 'formation_control', 'config', name),
                  os.path.join(os.path.dirname(__file__), '..', '..', 'config', name)]
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.insert(0, os.path.join(get_package_share_directory('formation_control'),
                                          'config', name))
    except (ImportError, LookupError, ValueError, OSError):
        pass
    for path in candidates:
        if os.path.exists(path):
            return os.path.abspath(path)
    raise FileNotFoundError(f'config/{name} is not installed')
