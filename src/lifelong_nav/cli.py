"""What the Python command-line tools in scripts/ share (ROS-free): the exit contract of docs/cli.md.

A bad argument or file -- every core error (lifelong_nav._core, all ValueErrors), a FileError, a MapError -- ends
the tool with one line ``prog: message`` on stderr and exit status 2, never a traceback.
"""

import argparse
import sys

CORE_MISSING = ("the lifelong_nav._core binding cannot be imported (%s); build it with `make build` and "
                "`source build/devel/setup.bash`")


class ArgumentParser(argparse.ArgumentParser):
    """argparse with the tools' exit contract: a bad argument is one line and exit 2."""

    def error(self, message):
        self.exit(2, "%s: %s\n" % (self.prog, message))


def run(prog, main, argv=None):
    """``main(argv)``'s exit status; a failure prints one line naming what is at fault and gives 2.

    The tools import the package's modules inside ``main`` so that a missing binding is reported the same way.
    """
    try:
        return main(argv)
    except ImportError as exc:
        message = CORE_MISSING % exc
    except (ValueError, OSError) as exc:
        message = str(exc)
        if isinstance(exc, OSError) and exc.filename:
            message = "%s: %s" % (exc.filename, exc.strerror or exc)
    except RecursionError:
        message = "the input is nested too deeply"
    except MemoryError:
        message = "out of memory"
    except KeyboardInterrupt:
        return 130
    sys.stderr.write("%s: %s\n" % (prog, " ".join(message.split())))
    return 2
