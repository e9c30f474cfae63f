"""What the bench reports say about the machine they ran on."""
import subprocess


def cpu_name():
    """The CPU's model name from lscpu, or "unknown CPU"."""
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"
