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

"""Slow work at a run's end, in a thread, saying every few seconds that it still runs."""
import threading
import time

PROGRESS_EVERY = 5.0       # s between the lines that say the work still goes on


def say_while(log, doing, done, work):
    """
    Run ``work()`` in a thread; log ``doing``, a line every 5 s while it runs, then ``done``.

    ``log`` an rclpy logger. An OSError or ValueError of ``work`` is logged, not raised:
    what was written before stays written.
    """
    log.info(doing)
    failed = []

    def guarded():
        try:
            work()
        except (OSError, ValueError) as exc:
            failed.append(exc)
    started = time.monotonic()
    worker = threading.Thread(target=guarded, name=done, daemon=True)
    worker.start()
    worker.join(PROGRESS_EVERY)
    while worker.is_alive():
        log.info(f'still {doing} ({time.monotonic() - started:.0f} s)')
        worker.join(PROGRESS_EVERY)
    if failed:
        log.error(f'{doing}: failed: {failed[0]}')
    else:
        log.info(f'{done} in {time.monotonic() - started:.1f} s')
