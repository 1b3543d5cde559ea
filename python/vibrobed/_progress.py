"""A text progress bar on stderr (used by vibrobed.run and vibrobed.sweep with progress=True)."""
import sys
import time


def _hms(seconds):
    s = int(seconds + 0.5)
    return f"{s // 3600}h{(s // 60) % 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


class ProgressBar:
    """Draws ``[#####     ]  50.0%  elapsed 0m03s  ETA 0m03s`` on one line of ``stream``.

    ``update(fraction)`` redraws at most every 0.2 s; ``close()`` ends the line. Works in a
    terminal and in Jupyter (which shows stderr).
    """

    def __init__(self, label="", stream=None, width=30):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.start = time.monotonic()
        self.last = 0.0
        self.shown = False

    def update(self, fraction, note=""):
        now = time.monotonic()
        if now - self.last < 0.2 and fraction < 1.0:
            return
        self.last = now
        fraction = min(max(fraction, 0.0), 1.0)
        elapsed = now - self.start
        eta = elapsed * (1.0 - fraction) / fraction if fraction > 0 else 0.0
        filled = int(fraction * self.width)
        bar = "#" * filled + " " * (self.width - filled)
        self.stream.write(f"\r{self.label}[{bar}] {100 * fraction:5.1f}%  elapsed {_hms(elapsed)}"
                          f"  ETA {_hms(eta)}{note} ")
        self.stream.flush()
        self.shown = True

    def close(self):
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
