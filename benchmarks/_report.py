"""What the benchmarks share: the machine's description and their output, printed and kept."""

import builtins
import platform


def cpu_model():
    """The processor's model name (from /proc/cpuinfo on Linux), or what platform knows."""
    try:
        with open("/proc/cpuinfo") as stream:
            for line in stream:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


class Report:
    """Lines printed to stdout as they come, and written to ``--out`` at the end."""

    def __init__(self):
        self.lines = []

    def print(self, text=""):
        self.lines.append(text)
        builtins.print(text, flush=True)

    def write(self, path):
        """Write the lines to `path` (nothing if `path` is None)."""
        if path:
            with open(path, "w", encoding="utf-8") as stream:
                stream.write("\n".join(self.lines) + "\n")
