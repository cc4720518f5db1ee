"""The `lancer` command of an installed wheel: runs the packaged C++ executable
(lancer/bin/lancer) with LANCER_PYTHON set to this interpreter, so that `lancer batch`
comes back to the Python that installed lancer (core/cli/python_forward.h)."""
import os
import sys


def main():
    exe = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bin", "lancer")
    if not os.access(exe, os.X_OK):
        print(f"lancer: {exe} is missing: this lancer package is not an installed wheel "
              "(in a source tree, run build/bin/lancer)", file=sys.stderr)
        return 1
    os.environ.setdefault("LANCER_PYTHON", sys.executable)
    os.execv(exe, [exe] + sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
