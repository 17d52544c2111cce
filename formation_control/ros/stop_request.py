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
A stop requested by a signal, remembered as a flag.

SIGINT (as a terminal's Ctrl-C sends to the whole process group) or SIGTERM; the process's
loop reads the flag between callbacks.

A process installs it first thing, before its heavy imports, so that no stop signal finds
Python's default handler (a KeyboardInterrupt traceback from wherever the import was).
The launcher starts its children with these signals blocked; installing unblocks them, so
a stop that arrived during the start is delivered then, not lost.
"""
import signal

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """A signal handler that remembers the first stop signal; later ones change nothing."""

    def __init__(self):
        self.signal = None

    def __call__(self, signum, frame):
        self.signal = self.signal or signal.Signals(signum).name

    def install(self):
        for s in STOP_SIGNALS:
            signal.signal(s, self)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)


STOP = StopRequest()     # the process's one stop request
