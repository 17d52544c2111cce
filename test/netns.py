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
Hosts for a test: Linux network namespaces joined by veth pairs to a bridge (root only).

Each host is a namespace with a loopback and one veth to a bridge in a namespace of its own,
an address on 10.213.0.0/24, a route for multicast (DDS discovery) and no default route:
nothing in it can reach the machine's real interfaces. ``close`` kills what runs inside and
deletes every namespace (their veths go with them), also after a failed test.
"""
import os
import shutil
import signal
import subprocess

SUBNET = '10.213.0'


def available():
    """Return why namespaces cannot be made here, or '' if they can."""
    if os.geteuid() != 0:
        return 'network namespaces need root'
    if shutil.which('ip') is None:
        return "the 'ip' tool (iproute2) is not installed"
    return ''


def ip(*args, ns=None):
    """Run ``ip args`` (in namespace ``ns``); return its output; a failure raises."""
    cmd = ['ip'] + (['-n', ns] if ns else []) + list(args)
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


class Network:
    """Hosts ``names`` on one bridge; namespaces named ``<prefix>_<name>``."""

    def __init__(self, names, prefix):
        self.prefix = prefix
        self.bridge = f'{prefix}_bridge'
        self.hosts = {name: f'{prefix}_{name}' for name in names}
        self.procs = []
        try:
            ip('netns', 'add', self.bridge)
            ip('link', 'add', 'br0', 'type', 'bridge', ns=self.bridge)
            ip('link', 'set', 'br0', 'up', ns=self.bridge)
            for k, (name, ns) in enumerate(self.hosts.items()):
                self._join(k, ns)
        except BaseException:
            self.close()
            raise

    def _join(self, k, ns):
        host_end, bridge_end = f'{self.prefix}h{k}', f'{self.prefix}b{k}'
        ip('netns', 'add', ns)
        ip('link', 'add', host_end, 'type', 'veth', 'peer', 'name', bridge_end)
        ip('link', 'set', host_end, 'netns', ns, 'name', 'eth0')
        ip('link', 'set', bridge_end, 'netns', self.bridge)
        ip('link', 'set', bridge_end, 'master', 'br0', ns=self.bridge)
        ip('link', 'set', bridge_end, 'up', ns=self.bridge)
        ip('link', 'set', 'lo', 'up', ns=ns)
        ip('addr', 'add', f'{SUBNET}.{k + 1}/24', 'dev', 'eth0', ns=ns)     # = address()
        ip('link', 'set', 'eth0', 'up', ns=ns)
        ip('route', 'add', '224.0.0.0/4', 'dev', 'eth0', ns=ns)

    def address(self, name):
        """Return host ``name``'s IPv4 address."""
        return f'{SUBNET}.{list(self.hosts).index(name) + 1}'

    def without_multicast(self):
        """Delete every host's multicast route: discovery must then go by unicast."""
        for ns in self.hosts.values():
            ip('route', 'del', '224.0.0.0/4', 'dev', 'eth0', ns=ns)

    def links(self, name):
        """Return the interface names of host ``name`` (or 'bridge')."""
        ns = self.bridge if name == 'bridge' else self.hosts[name]
        return [line.split(':')[1].strip().split('@')[0]
                for line in ip('-o', 'link', 'show', ns=ns).splitlines()]

    def routes(self, name):
        return ip('route', 'show', 'table', 'all', ns=self.hosts[name])

    def start(self, name, argv, env, log):
        """Start ``argv`` on host ``name`` with ``env``, its output to the file ``log``."""
        with open(log, 'w', encoding='utf-8') as out:
            proc = subprocess.Popen(['ip', 'netns', 'exec', self.hosts[name], *argv], env=env,
                                    stdout=out, stderr=subprocess.STDOUT, text=True)
        self.procs.append(proc)
        return proc

    def cut(self, name, up=False):
        """Take host ``name``'s link to the bridge down (``up``: bring it back)."""
        k = list(self.hosts).index(name)
        ip('link', 'set', f'{self.prefix}b{k}', 'up' if up else 'down', ns=self.bridge)

    def close(self):
        """Kill every process in the namespaces, then delete them."""
        for proc in self.procs:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in self.procs:
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for ns in [*self.hosts.values(), self.bridge]:
            for pid in subprocess.run(['ip', 'netns', 'pids', ns], capture_output=True,
                                      text=True).stdout.split():
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except ProcessLookupError:
                    pass
            subprocess.run(['ip', 'netns', 'delete', ns], capture_output=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
