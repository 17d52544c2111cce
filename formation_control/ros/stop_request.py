"""A stop requested by a signal (SIGINT, as a terminal's Ctrl-C sends to the whole process
group, or SIGTERM), remembered as a flag that the process's loop reads between callbacks.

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
